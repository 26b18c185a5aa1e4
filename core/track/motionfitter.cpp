#include "core/track/motionfitter.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace ls {

namespace {

using Mat68x3 = Eigen::Matrix<double, 68, 3>;

constexpr double kPi = 3.14159265358979323846;
constexpr int kTrimmedPoints = 61;  // the best 90% of the 68

Mat68x3 landmarksOf(const FaceModel& face, const float* frame) {
    Vertices v;
    face.pose(frame, v);
    const Vertices p = surfacePositions(v, face.triangles(), face.landmarks());
    return p.cast<double>();
}

Eigen::Vector2d eyeCentre(const Landmarks2D& p, int first) {
    return p.block<6, 2>(first, 0).colwise().mean().transpose();
}

Eigen::Vector3d eyeCentre3(const Mat68x3& p, int first) {
    return p.block<6, 3>(first, 0).colwise().mean().transpose();
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
    Eigen::Matrix3d m;
    m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return m;
}

// The model frame (x subject's left, y up, z towards the camera) seen by a camera
// (x right, y down, z forward): flip y and z.
Eigen::Vector3d modelToCamera(const Eigen::Vector3d& v) {
    return {v.x(), -v.y(), -v.z()};
}

}  // namespace

Eigen::Matrix3d rotationFromAxisAngle(const Eigen::Vector3d& v) {
    const double a = v.norm();
    if (a < 1e-12)
        return Eigen::Matrix3d::Identity() + skew(v);
    return Eigen::AngleAxisd(a, v / a).toRotationMatrix();
}

Eigen::Vector3d axisAngleFromRotation(const Eigen::Matrix3d& r) {
    const Eigen::AngleAxisd aa(r);
    return aa.axis() * aa.angle();
}

PinholeCamera PinholeCamera::forVideo(int width, int height, double focalPx) {
    PinholeCamera c;
    c.cx = 0.5 * width;
    c.cy = 0.5 * height;
    c.focal = focalPx > 0 ? focalPx : 0.5 * std::max(width, height) / std::tan(25.0 * kPi / 180.0);
    return c;
}

Result<MotionFitter> MotionFitter::create(const FaceModel& face,
                                          const MotionFitSettings& settings) {
    if (face.landmarks().size() != size_t(kLandmarkCount))
        return makeError(ErrorCode::NotFound,
                         face.name() +
                             ": the face model has no 68-point landmark embedding; "
                             "tracking needs one");
    for (int e : settings.expressions)
        if (e < 0 || e >= kExpressionDims)
            return makeError(ErrorCode::InvalidArgument, "tracking: expression index " +
                                                             std::to_string(e) + " outside 0.." +
                                                             std::to_string(kExpressionDims - 1));
    MotionFitter f;
    f.m_face = &face;
    f.m_settings = settings;
    std::vector<float> frame(kMotionDims, 0.0f);
    const Mat68x3 neutral = landmarksOf(face, frame.data());
    f.m_iod = (eyeCentre3(neutral, 42) - eyeCentre3(neutral, 36)).norm();
    if (!(f.m_iod > 1e-6))
        return makeError(ErrorCode::Value,
                         face.name() + ": landmarks 36-47 (the eyes) coincide; cannot track");

    // Landmark effect of each expression component: blendshapes are linear, one unit suffices.
    std::vector<Mat68x3> all(kExpressionDims);
    f.m_effect.assign(kExpressionDims, 0.0);
    for (int k = 0; k < kExpressionDims; ++k) {
        frame.assign(kMotionDims, 0.0f);
        frame[size_t(k)] = 1.0f;
        all[size_t(k)] = landmarksOf(face, frame.data()) - neutral;
        f.m_effect[size_t(k)] = std::sqrt(all[size_t(k)].squaredNorm() / 68.0) / f.m_iod;
    }
    if (!settings.expressions.empty()) {
        f.m_expressions = settings.expressions;
    } else if (face.name() == "proxy") {
        f.m_expressions = {0, 1, 2, 3, 4};
    } else {
        std::vector<int> order(kExpressionDims);
        for (int k = 0; k < kExpressionDims; ++k)
            order[size_t(k)] = k;
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
            return f.m_effect[size_t(a)] > f.m_effect[size_t(b)];
        });
        for (int k : order)
            if (int(f.m_expressions.size()) < settings.maxExpressions &&
                f.m_effect[size_t(k)] >= settings.minEffect)
                f.m_expressions.push_back(k);
        std::sort(f.m_expressions.begin(), f.m_expressions.end());
    }
    for (int k : f.m_expressions)
        f.m_basis.push_back(all[size_t(k)]);

    // The jaw acts through skinning (a rotation): tabulate it.
    const int steps = int(std::lround(0.8 / f.m_jawStep)) + 1;  // -0.2 .. 0.6 rad
    for (int i = 0; i < steps; ++i) {
        frame.assign(kMotionDims, 0.0f);
        frame[kJawOffset] = float(f.m_jawMin + i * f.m_jawStep);
        f.m_jawTable.push_back(landmarksOf(face, frame.data()));
    }
    const int zero = int(std::lround(-f.m_jawMin / f.m_jawStep));
    f.m_jawEffect =
        std::sqrt((f.m_jawTable[size_t(zero + 5)] - f.m_jawTable[size_t(zero)]).squaredNorm() /
                  68.0) /
        (5 * f.m_jawStep) / f.m_iod;

    f.m_weights.fill(1.0);
    for (int i = 0; i <= 16; ++i)
        if (i < 6 || i > 10)
            f.m_weights[size_t(i)] = settings.contourWeight;
    return f;
}

void MotionFitter::jawLandmarks(double theta, Mat68x3& out, Mat68x3* derivative) const {
    const double pos = (theta - m_jawMin) / m_jawStep;
    const int last = int(m_jawTable.size()) - 1;
    const int k = std::clamp(int(std::floor(pos)), 0, last - 1);
    const double u = pos - k;  // may fall outside [0, 1] at the ends: linear extrapolation
    out = (1.0 - u) * m_jawTable[size_t(k)] + u * m_jawTable[size_t(k + 1)];
    if (derivative)
        *derivative = (m_jawTable[size_t(k + 1)] - m_jawTable[size_t(k)]) / m_jawStep;
}

Eigen::Matrix<double, 68, 3> MotionFitter::headLandmarks(const FitState& state) const {
    Mat68x3 l;
    jawLandmarks(state.jaw, l, nullptr);
    for (size_t k = 0; k < m_basis.size() && Eigen::Index(k) < state.expression.size(); ++k)
        l += state.expression(Eigen::Index(k)) * m_basis[k];
    return l;
}

Eigen::MatrixX3d MotionFitter::toCamera(const FitState& state, const Eigen::MatrixX3d& pts) const {
    Eigen::MatrixX3d out(pts.rows(), 3);
    for (Eigen::Index i = 0; i < pts.rows(); ++i)
        out.row(i) = (modelToCamera(state.rotation * pts.row(i).transpose()) + state.translation)
                         .transpose();
    return out;
}

Landmarks2D MotionFitter::project(const FitState& state, const PinholeCamera& cam) const {
    const Eigen::MatrixX3d p = toCamera(state, headLandmarks(state));
    Landmarks2D out;
    for (int i = 0; i < 68; ++i) {
        const double z = std::max(p(i, 2), 1e-6);
        out(i, 0) = cam.focal * p(i, 0) / z + cam.cx;
        out(i, 1) = cam.focal * p(i, 1) / z + cam.cy;
    }
    return out;
}

void MotionFitter::toMotion(const FitState& state, float* frame) const {
    std::fill(frame, frame + kMotionDims, 0.0f);
    for (size_t k = 0; k < m_expressions.size() && Eigen::Index(k) < state.expression.size(); ++k)
        frame[m_expressions[k]] = float(state.expression(Eigen::Index(k)));
    const Eigen::Vector3d aa = axisAngleFromRotation(state.rotation);
    for (int i = 0; i < 3; ++i)
        frame[kRotationOffset + i] = float(aa(i));
    frame[kJawOffset] = float(state.jaw);
}

FitResult MotionFitter::fit(const Landmarks2D& x, const PinholeCamera& cam,
                            const FitState* start) const {
    const int nExp = int(m_basis.size());
    const int n = 7 + nExp;
    const double iodPx = std::max(1.0, (eyeCentre(x, 42) - eyeCentre(x, 36)).norm());
    const double invS = 1.0 / iodPx;

    FitState s;
    if (start && start->valid && start->expression.size() == nExp) {
        s = *start;
    } else {
        s.expression = Eigen::VectorXd::Zero(nExp);
        const Eigen::Vector2d eye = eyeCentre(x, 42) - eyeCentre(x, 36);
        const double alpha = std::atan2(eye.y(), eye.x());
        s.rotation = Eigen::AngleAxisd(-alpha, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        const Mat68x3 l = headLandmarks(s);
        const Eigen::Vector3d c = modelToCamera(s.rotation * l.colwise().mean().transpose());
        const Eigen::Vector2d centre = x.colwise().mean().transpose();
        const double z = cam.focal * m_iod / iodPx;
        s.translation = Eigen::Vector3d((centre.x() - cam.cx) * z / cam.focal - c.x(),
                                        (centre.y() - cam.cy) * z / cam.focal - c.y(), z - c.z());
    }
    s.valid = true;

    const double expPrior = m_settings.landmarkNoise / m_settings.expressionPriorStd;
    const double jawPrior = m_settings.landmarkNoise / m_settings.jawPriorStd;

    // Residuals (136 data + priors) and optionally the Jacobian.
    const int rows = 136 + 1 + nExp;
    const double delta = m_settings.robustScale;
    auto evaluate = [&](const FitState& st, Eigen::VectorXd& r, Eigen::MatrixXd* jac,
                        double* cost) {
        *cost = 0.0;
        Mat68x3 l, dJaw;
        jawLandmarks(st.jaw, l, &dJaw);
        for (int k = 0; k < nExp; ++k)
            l += st.expression(k) * m_basis[size_t(k)];
        r.resize(rows);
        if (jac)
            jac->setZero(rows, n);
        for (int i = 0; i < 68; ++i) {
            const Eigen::Vector3d li = l.row(i).transpose();
            const Eigen::Vector3d y = st.rotation * li;
            const Eigen::Vector3d p = modelToCamera(y) + st.translation;
            const double z = std::max(p.z(), 1e-6);
            const double ex = (cam.focal * p.x() / z + cam.cx - x(i, 0)) * invS;
            const double ey = (cam.focal * p.y() / z + cam.cy - x(i, 1)) * invS;
            // Huber loss on the point's error (in inter-ocular units), by reweighting: a
            // point far off (occluded, mislocated) pulls with constant, not growing, force.
            const double e = std::sqrt(ex * ex + ey * ey);
            const double wi = m_weights[size_t(i)];
            const double huber = e <= delta ? 1.0 : std::sqrt(delta / e);
            *cost += wi * wi * (e <= delta ? e * e : delta * (2.0 * e - delta));
            const double w = wi * huber * invS;
            r(2 * i) = wi * huber * ex;
            r(2 * i + 1) = wi * huber * ey;
            if (!jac)
                continue;
            Eigen::Matrix<double, 2, 3> dp;
            dp << cam.focal / z, 0, -cam.focal * p.x() / (z * z), 0, cam.focal / z,
                -cam.focal * p.y() / (z * z);
            dp *= w;
            Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
            const Eigen::Matrix3d cr = flip * st.rotation;
            jac->block<2, 3>(2 * i, 0) = dp * (-cr * skew(li));
            jac->block<2, 3>(2 * i, 3) = dp;
            jac->block<2, 1>(2 * i, 6) = dp * (cr * dJaw.row(i).transpose());
            for (int k = 0; k < nExp; ++k)
                jac->block<2, 1>(2 * i, 7 + k) = dp * (cr * m_basis[size_t(k)].row(i).transpose());
        }
        r(136) = jawPrior * st.jaw;
        *cost += r(136) * r(136);
        if (jac)
            (*jac)(136, 6) = jawPrior;
        for (int k = 0; k < nExp; ++k) {
            r(137 + k) = expPrior * st.expression(k);
            *cost += r(137 + k) * r(137 + k);
            if (jac)
                (*jac)(137 + k, 7 + k) = expPrior;
        }
    };

    Eigen::VectorXd r, rNew;
    Eigen::MatrixXd jac;
    double cost = 0.0, costNew = 0.0;
    evaluate(s, r, &jac, &cost);
    double mu = 1e-3;
    int it = 0;
    for (; it < m_settings.maxIterations; ++it) {
        const Eigen::MatrixXd h = jac.transpose() * jac;
        const Eigen::VectorXd g = jac.transpose() * r;
        bool improved = false;
        Eigen::VectorXd step;
        for (int tries = 0; tries < 8 && !improved; ++tries) {
            Eigen::MatrixXd a = h;
            a.diagonal() += mu * (h.diagonal().array() + 1e-9).matrix();
            step = -a.ldlt().solve(g);
            FitState t = s;
            t.rotation = s.rotation * rotationFromAxisAngle(step.segment<3>(0));
            t.translation += step.segment<3>(3);
            t.jaw = std::clamp(s.jaw + step(6), -0.2, 0.6);
            t.expression += step.segment(7, nExp);
            evaluate(t, rNew, nullptr, &costNew);
            const double c = costNew;
            if (c < cost && t.translation.z() > 1e-3) {
                improved = true;
                s = t;
                cost = c;
                mu = std::max(1e-7, mu / 3.0);
            } else {
                mu *= 4.0;
            }
        }
        if (!improved || step.norm() < 1e-7)
            break;
        evaluate(s, r, &jac, &cost);
    }

    FitResult out;
    out.state = s;
    out.iterations = it;
    // Trimmed: the worst 10% of the points (occluded, mislocated) do not count.
    const Landmarks2D proj = project(s, cam);
    std::array<double, 68> err{};
    for (int i = 0; i < 68; ++i)
        err[size_t(i)] = (proj.row(i) - x.row(i)).squaredNorm();
    std::sort(err.begin(), err.end());
    double sum = 0;
    for (int i = 0; i < kTrimmedPoints; ++i)
        sum += err[size_t(i)];
    out.rmsPixels = std::sqrt(sum / kTrimmedPoints);
    out.rmsRelative = out.rmsPixels / iodPx;
    return out;
}

}  // namespace ls
