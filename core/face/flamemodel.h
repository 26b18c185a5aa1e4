#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/base/npz.h"
#include "core/base/result.h"
#include "core/face/facemodel.h"

namespace ls {

// A user-supplied FLAME model (the licence forbids shipping it) read from a .npz converted from
// the official generic_model.pkl by scripts/flame_to_npz.py (docs/face.md). Keys, V vertices,
// J joints (5 in FLAME: root/global, neck, jaw, right eye, left eye), F triangles:
//   v_template   (V, 3)        float   the mean head, metres
//   shapedirs    (V, 3, S + E) float   S identity components, then E expression components
//   posedirs     (V, 3, 9(J-1)) float  pose-corrective blendshapes over the non-root joints'
//                                      (R - I), row-major, as in FLAME/SMPL
//   J_regressor  (J, V)        float   joint locations from the shaped vertices (dense)
//   weights      (V, J)        float   linear blend skinning weights
//   kintree_table (2, J)       int     row 0 parents (root: -1 or any value >= J), row 1 ids
//   f            (F, 3)        int     triangles (vertex ids)
//   num_shape    ()            int     optional: S; without it S = K - 100 when K > 100 (the
//                                      FLAME layout of 300 + 100), else 0
//   lmk_faces_idx (68,) int, lmk_bary_coords (68, 3) float: optional 68-point embedding
// Posing: identity coefficients are zero; expression = the frame's 50 columns (the first 50 of
// the E components; missing ones are ignored); joint 0 takes the global rotation (50:53), joint
// 2 the jaw (53:56), the neck and eyes stay at rest; pose correctives are applied; joints are
// regressed from the expression-shaped vertices, as FLAME does.
class FlameModel final : public FaceModel {
public:
    // Io/Format from reading the archive; NotFound naming the file and the missing key; Shape
    // naming the file, the key, the expected and the found shape; Value for out-of-range
    // triangle/landmark ids or a kinematic tree whose parents do not come first.
    static Result<std::unique_ptr<FlameModel>> load(const std::string& path);
    // Same, from arrays in memory; `name` stands for the file in messages.
    static Result<std::unique_ptr<FlameModel>> fromArchive(const NpzArchive& archive,
                                                           const std::string& name);

    std::string name() const override { return m_name; }
    int vertexCount() const override { return int(m_template.rows()); }
    const Triangles& triangles() const override { return m_triangles; }
    const VertexColors& vertexColors() const override { return m_colors; }
    const Vertices& neutral() const override { return m_template; }
    void pose(const float* frame, Vertices& out) const override;
    const std::vector<SurfacePoint>& landmarks() const override { return m_landmarks; }
    using FaceModel::pose;
    // FLAME's joints and skinning weights (the four largest per vertex, renormalised); not
    // exact: the pose-corrective blendshapes and the joints' shift with the expression are left
    // out.
    FaceSkeleton skeleton() const override;

    int jointCount() const { return int(m_parents.size()); }
    int shapeComponents() const { return m_shapeCount; }
    // Expression components used (at most 50).
    int expressionComponents() const { return int(m_exprDirs.cols()); }
    // Joint positions at rest (J x 3), from J_regressor and the template.
    Eigen::MatrixXf restJoints() const;

private:
    FlameModel() = default;

    std::string m_name;
    Vertices m_template;
    Triangles m_triangles;
    VertexColors m_colors;
    Eigen::MatrixXf m_exprDirs;        // (3V) x E', row 3v+k
    Eigen::MatrixXf m_poseDirs;        // (3V) x 9(J-1)
    Eigen::MatrixXf m_jointRegressor;  // J x V
    Eigen::MatrixXf m_jointTemplate;   // J x 3: J_regressor * v_template
    Eigen::MatrixXf m_jointExprDirs;   // (3J) x E': J_regressor applied to the expression dirs
    Eigen::MatrixXf m_weights;         // V x J
    std::vector<int> m_parents;        // J, -1 for the root
    int m_shapeCount = 0;
    std::vector<SurfacePoint> m_landmarks;
};

}  // namespace ls
