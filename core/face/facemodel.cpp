#include "core/face/facemodel.h"

#include <array>
#include <cmath>
#include <cstdio>

#include <Eigen/Geometry>

namespace ls {

Vertices FaceModel::pose(const MotionSequence& motion, int t) const {
    Vertices out;
    pose(motion.data().row(t).data(), out);
    return out;
}

Vertices FaceModel::expressionShape(int k) const {
    if (k < 0 || k >= kExpressionDims)
        return Vertices::Zero(vertexCount(), 3);
    std::array<float, kMotionDims> frame{};
    frame[size_t(k)] = 1.0f;
    Vertices shaped;
    pose(frame.data(), shaped);
    return shaped - neutral();
}

std::string FaceModel::expressionName(int k) const {
    char name[24];
    std::snprintf(name, sizeof name, "expression%02d", k);
    return name;
}

Vertices FaceModel::poseLandmarks(const float* frame) const {
    Vertices posed;
    pose(frame, posed);
    return surfacePositions(posed, triangles(), landmarks());
}

Eigen::Matrix3f axisAngleToMatrix(const float* axisAngle) {
    const Eigen::Vector3f v(axisAngle[0], axisAngle[1], axisAngle[2]);
    const float angle = v.norm();
    if (angle < 1e-8f)
        return Eigen::Matrix3f::Identity();
    return Eigen::AngleAxisf(angle, v / angle).toRotationMatrix();
}

Vertices surfacePositions(const Vertices& vertices, const Triangles& triangles,
                          const std::vector<SurfacePoint>& points) {
    Vertices out(Eigen::Index(points.size()), 3);
    for (size_t i = 0; i < points.size(); ++i) {
        const SurfacePoint& p = points[i];
        Eigen::RowVector3f pos = Eigen::RowVector3f::Zero();
        if (p.triangle >= 0 && p.triangle < triangles.rows()) {
            for (int k = 0; k < 3; ++k) {
                const int v = triangles(p.triangle, k);
                if (v >= 0 && v < vertices.rows())
                    pos += p.weights[size_t(k)] * vertices.row(v);
            }
        }
        out.row(Eigen::Index(i)) = pos;
    }
    return out;
}

Vertices vertexNormals(const Vertices& vertices, const Triangles& triangles) {
    Vertices normals = Vertices::Zero(vertices.rows(), 3);
    const Eigen::Index n = vertices.rows();
    for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
        const int a = triangles(t, 0), b = triangles(t, 1), c = triangles(t, 2);
        if (a < 0 || b < 0 || c < 0 || a >= n || b >= n || c >= n)
            continue;
        // The cross product's length is twice the area: summing it weights by area.
        const Eigen::RowVector3f e1 = vertices.row(b) - vertices.row(a);
        const Eigen::RowVector3f e2 = vertices.row(c) - vertices.row(a);
        const Eigen::RowVector3f f = e1.cross(e2);
        normals.row(a) += f;
        normals.row(b) += f;
        normals.row(c) += f;
    }
    for (Eigen::Index i = 0; i < n; ++i) {
        const float len = normals.row(i).norm();
        if (len > 1e-20f)
            normals.row(i) /= len;
        else
            normals.row(i) << 0.0f, 0.0f, 1.0f;
    }
    return normals;
}

}  // namespace ls
