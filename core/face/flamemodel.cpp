#include "core/face/flamemodel.h"

#include <algorithm>
#include <filesystem>
#include <numeric>

namespace ls {

namespace {

std::string shapeText(const std::vector<long>& dims) {
    std::string s = "(";
    for (size_t i = 0; i < dims.size(); ++i) {
        if (i)
            s += ", ";
        s += dims[i] < 0 ? std::string("any") : std::to_string(dims[i]);
    }
    if (dims.size() == 1)
        s += ",";
    return s + ")";
}

// Looks up `key` and checks its shape against `expected` (-1 = any extent).
Result<const NpyArray*> getArray(const NpzArchive& a, const std::string& file,
                                 const std::string& key, const std::vector<long>& expected,
                                 const std::string& meaning) {
    const auto it = a.find(key);
    if (it == a.end())
        return makeError(ErrorCode::NotFound, file + ": missing key '" + key + "' (expected " +
                                                  shapeText(expected) + ", " + meaning + ")");
    const NpyArray& arr = it->second;
    bool ok = arr.isNumeric() && arr.shape.size() == expected.size();
    for (size_t i = 0; ok && i < expected.size(); ++i)
        ok = expected[i] < 0 || long(arr.shape[i]) == expected[i];
    if (!ok)
        return makeError(ErrorCode::Shape, file + ": key '" + key + "': expected shape " +
                                               shapeText(expected) + ", found " +
                                               arr.shapeString() + " " + dtypeName(arr.dtype));
    return &arr;
}

Result<std::vector<float>> floats(const NpyArray& a, const std::string& file,
                                  const std::string& key) {
    auto v = a.toFloats();
    if (!v.ok())
        return v.error().withContext(file + ": key '" + key + "'");
    return v;
}

Result<std::vector<int64_t>> ints(const NpyArray& a, const std::string& file,
                                  const std::string& key) {
    auto v = a.toInt64s();
    if (!v.ok())
        return v.error().withContext(file + ": key '" + key + "'");
    return v;
}

}  // namespace

Result<std::unique_ptr<FlameModel>> FlameModel::load(const std::string& path) {
    LS_ASSIGN_OR_RETURN(NpzArchive archive, readNpz(path));
    return fromArchive(archive, path);
}

Result<std::unique_ptr<FlameModel>> FlameModel::fromArchive(const NpzArchive& a,
                                                            const std::string& file) {
    std::unique_ptr<FlameModel> m(new FlameModel());
    m->m_name = "flame:" + std::filesystem::path(file).filename().string();

    LS_ASSIGN_OR_RETURN(const NpyArray* vt,
                        getArray(a, file, "v_template", {-1, 3}, "the template vertices"));
    const long V = long(vt->shape[0]);
    if (V < 3)
        return makeError(ErrorCode::Shape, file +
                                               ": key 'v_template': expected at least 3 "
                                               "vertices, found " +
                                               vt->shapeString());
    LS_ASSIGN_OR_RETURN(const NpyArray* kt,
                        getArray(a, file, "kintree_table", {2, -1}, "the kinematic tree"));
    const long J = long(kt->shape[1]);
    if (J < 3)
        return makeError(ErrorCode::Shape,
                         file +
                             ": key 'kintree_table': expected at least 3 joints (root, neck, "
                             "jaw), found " +
                             kt->shapeString());
    LS_ASSIGN_OR_RETURN(const NpyArray* sd, getArray(a, file, "shapedirs", {V, 3, -1},
                                                     "the shape and expression blendshapes"));
    LS_ASSIGN_OR_RETURN(const NpyArray* pd, getArray(a, file, "posedirs", {V, 3, 9 * (J - 1)},
                                                     "the pose-corrective blendshapes"));
    LS_ASSIGN_OR_RETURN(const NpyArray* jr,
                        getArray(a, file, "J_regressor", {J, V}, "the joint regressor"));
    LS_ASSIGN_OR_RETURN(const NpyArray* wt,
                        getArray(a, file, "weights", {V, J}, "the skinning weights"));
    LS_ASSIGN_OR_RETURN(const NpyArray* ft, getArray(a, file, "f", {-1, 3}, "the triangles"));

    // Template.
    LS_ASSIGN_OR_RETURN(std::vector<float> tv, floats(*vt, file, "v_template"));
    m->m_template = Eigen::Map<const Vertices>(tv.data(), V, 3);

    // Kinematic tree: parents must precede their children (FLAME's order).
    LS_ASSIGN_OR_RETURN(std::vector<int64_t> tree, ints(*kt, file, "kintree_table"));
    m->m_parents.assign(size_t(J), -1);
    for (long j = 0; j < J; ++j) {
        const int64_t parent = tree[size_t(j)];
        const int64_t id = tree[size_t(J + j)];
        if (id != j)
            return makeError(ErrorCode::Value, file +
                                                   ": key 'kintree_table': expected joint ids "
                                                   "0..J-1 in order in row 1, found " +
                                                   std::to_string(id) + " at column " +
                                                   std::to_string(j));
        if (j == 0)
            continue;
        if (parent < 0 || parent >= j)
            return makeError(ErrorCode::Value, file + ": key 'kintree_table': joint " +
                                                   std::to_string(j) + " has parent " +
                                                   std::to_string(parent) +
                                                   " (expected an earlier joint)");
        m->m_parents[size_t(j)] = int(parent);
    }

    // Blendshapes: shape components first, then expression.
    const long K = long(sd->shape[2]);
    long S = K > 100 ? K - 100 : 0;
    if (auto it = a.find("num_shape"); it != a.end()) {
        auto v = it->second.toInt64s();
        if (!v.ok() || v->size() != 1)
            return makeError(ErrorCode::Shape, file +
                                                   ": key 'num_shape': expected one integer, "
                                                   "found " +
                                                   it->second.shapeString());
        S = long((*v)[0]);
        if (S < 0 || S > K)
            return makeError(ErrorCode::Value, file + ": key 'num_shape': " + std::to_string(S) +
                                                   " is outside 0.." + std::to_string(K) +
                                                   " (the components of 'shapedirs')");
    }
    m->m_shapeCount = int(S);
    const long E = std::min<long>(K - S, kExpressionDims);
    LS_ASSIGN_OR_RETURN(std::vector<float> sdv, floats(*sd, file, "shapedirs"));
    m->m_exprDirs.resize(3 * V, E);
    for (long r = 0; r < 3 * V; ++r)
        for (long e = 0; e < E; ++e)
            m->m_exprDirs(r, e) = sdv[size_t(r * K + S + e)];

    LS_ASSIGN_OR_RETURN(std::vector<float> pdv, floats(*pd, file, "posedirs"));
    const long P = 9 * (J - 1);
    m->m_poseDirs =
        Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            pdv.data(), 3 * V, P);

    LS_ASSIGN_OR_RETURN(std::vector<float> jrv, floats(*jr, file, "J_regressor"));
    m->m_jointRegressor =
        Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            jrv.data(), J, V);
    m->m_jointTemplate = m->m_jointRegressor * m->m_template;
    m->m_jointExprDirs.resize(3 * J, E);
    for (long e = 0; e < E; ++e) {
        const Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>> d(
            m->m_exprDirs.col(e).data(), V, 3);
        const Eigen::Matrix<float, Eigen::Dynamic, 3> jd = m->m_jointRegressor * d;
        for (long j = 0; j < J; ++j)
            for (int k = 0; k < 3; ++k)
                m->m_jointExprDirs(3 * j + k, e) = jd(j, k);
    }

    LS_ASSIGN_OR_RETURN(std::vector<float> wv, floats(*wt, file, "weights"));
    m->m_weights =
        Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            wv.data(), V, J);

    LS_ASSIGN_OR_RETURN(std::vector<int64_t> fv, ints(*ft, file, "f"));
    const long F = long(ft->shape[0]);
    m->m_triangles.resize(F, 3);
    for (long i = 0; i < F * 3; ++i) {
        if (fv[size_t(i)] < 0 || fv[size_t(i)] >= V)
            return makeError(ErrorCode::Value, file + ": key 'f': triangle " +
                                                   std::to_string(i / 3) + " uses vertex " +
                                                   std::to_string(fv[size_t(i)]) +
                                                   " (expected 0.." + std::to_string(V - 1) + ")");
        m->m_triangles(i / 3, i % 3) = int(fv[size_t(i)]);
    }

    m->m_colors = VertexColors::Constant(V, 3, 0.0f);
    m->m_colors.col(0).setConstant(0.85f);
    m->m_colors.col(1).setConstant(0.68f);
    m->m_colors.col(2).setConstant(0.58f);

    // Optional landmark embedding (both keys or neither).
    const bool hasIdx = a.count("lmk_faces_idx") > 0, hasBary = a.count("lmk_bary_coords") > 0;
    if (hasIdx != hasBary)
        return makeError(ErrorCode::NotFound,
                         file + ": missing key '" +
                             std::string(hasIdx ? "lmk_bary_coords" : "lmk_faces_idx") +
                             "' (the landmark embedding needs both lmk_faces_idx (68,) and "
                             "lmk_bary_coords (68, 3))");
    if (hasIdx) {
        LS_ASSIGN_OR_RETURN(const NpyArray* li, getArray(a, file, "lmk_faces_idx", {kLandmarkCount},
                                                         "landmark triangles"));
        LS_ASSIGN_OR_RETURN(const NpyArray* lb,
                            getArray(a, file, "lmk_bary_coords", {kLandmarkCount, 3},
                                     "landmark barycentric weights"));
        LS_ASSIGN_OR_RETURN(std::vector<int64_t> idx, ints(*li, file, "lmk_faces_idx"));
        LS_ASSIGN_OR_RETURN(std::vector<float> bary, floats(*lb, file, "lmk_bary_coords"));
        m->m_landmarks.resize(size_t(kLandmarkCount));
        for (int i = 0; i < kLandmarkCount; ++i) {
            if (idx[size_t(i)] < 0 || idx[size_t(i)] >= F)
                return makeError(ErrorCode::Value,
                                 file + ": key 'lmk_faces_idx': landmark " + std::to_string(i) +
                                     " uses triangle " + std::to_string(idx[size_t(i)]) +
                                     " (expected 0.." + std::to_string(F - 1) + ")");
            m->m_landmarks[size_t(i)].triangle = int(idx[size_t(i)]);
            for (int k = 0; k < 3; ++k)
                m->m_landmarks[size_t(i)].weights[size_t(k)] = bary[size_t(i * 3 + k)];
        }
    }
    return m;
}

Eigen::MatrixXf FlameModel::restJoints() const {
    return m_jointTemplate;
}

FaceSkeleton FlameModel::skeleton() const {
    static const char* const kNames[] = {"root", "neck", "jaw", "eye_right", "eye_left"};
    FaceSkeleton s;
    const int J = jointCount();
    for (int j = 0; j < J; ++j) {
        FaceJoint joint;
        joint.name = j < 5 ? kNames[j] : "joint" + std::to_string(j);
        joint.parent = m_parents[size_t(j)];
        joint.origin = m_jointTemplate.row(j).transpose();
        joint.drive = j == 0 ? JointDrive::Head : j == 2 ? JointDrive::Jaw : JointDrive::None;
        s.joints.push_back(joint);
    }
    const Eigen::Index V = m_template.rows();
    s.influenceJoints.setZero(V, 4);
    s.influenceWeights.setZero(V, 4);
    std::vector<int> order(static_cast<size_t>(J));
    for (Eigen::Index v = 0; v < V; ++v) {
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(),
                         [&](int a, int b) { return m_weights(v, a) > m_weights(v, b); });
        float sum = 0;
        for (int i = 0; i < 4; ++i) {
            // Slots past the joint count (a model of under four joints) weigh nothing.
            const int j = i < J ? order[size_t(i)] : i;
            const float w = i < J ? std::max(m_weights(v, j), 0.0f) : 0.0f;
            s.influenceJoints(v, i) = std::min(j, std::max(J - 1, 0));
            s.influenceWeights(v, i) = w;
            sum += w;
        }
        if (sum > 0)
            s.influenceWeights.row(v) /= sum;
        else
            s.influenceWeights.row(v) << 1, 0, 0, 0;
    }
    s.exact = false;
    s.approximation =
        "FLAME's pose-corrective blendshapes and the joints' shift with the expression are "
        "left out";
    return s;
}

void FlameModel::pose(const float* frame, Vertices& out) const {
    const Eigen::Index V = m_template.rows();
    const int J = jointCount();
    const Eigen::Index E = m_exprDirs.cols();

    // Expression-shaped vertices and joints.
    Eigen::VectorXf expr(E);
    for (Eigen::Index e = 0; e < E; ++e)
        expr(e) = frame[e];
    out = m_template;
    Eigen::Map<Eigen::VectorXf> flat(out.data(), 3 * V);
    if (E > 0 && !expr.isZero(0.0f))
        flat += m_exprDirs * expr;
    Eigen::MatrixXf joints = m_jointTemplate;  // J x 3
    if (E > 0) {
        const Eigen::VectorXf jd = m_jointExprDirs * expr;
        for (int j = 0; j < J; ++j)
            joints.row(j) += jd.segment<3>(3 * j).transpose();
    }

    // Joint rotations: root = global, joint 2 = jaw, the others at rest.
    std::vector<Eigen::Matrix3f> rot(static_cast<size_t>(J), Eigen::Matrix3f::Identity());
    rot[0] = axisAngleToMatrix(frame + kRotationOffset);
    rot[2] = axisAngleToMatrix(frame + kJawOffset);

    // Pose correctives over the non-root joints' (R - I), row-major.
    Eigen::VectorXf feature(9 * (J - 1));
    for (int j = 1; j < J; ++j) {
        const Eigen::Matrix3f d = rot[size_t(j)] - Eigen::Matrix3f::Identity();
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                feature(9 * (j - 1) + 3 * r + c) = d(r, c);
    }
    if (!feature.isZero(0.0f))
        flat += m_poseDirs * feature;

    // Forward kinematics, then the skinning transforms A_j = G_j * [I | -J_j].
    std::vector<Eigen::Matrix3f> gr(static_cast<size_t>(J));
    std::vector<Eigen::Vector3f> gt(static_cast<size_t>(J));
    for (int j = 0; j < J; ++j) {
        const Eigen::Vector3f jj = joints.row(j).transpose();
        if (j == 0) {
            gr[0] = rot[0];
            gt[0] = jj;
        } else {
            const int p = m_parents[size_t(j)];
            const Eigen::Vector3f local = jj - joints.row(p).transpose();
            gr[size_t(j)] = gr[size_t(p)] * rot[size_t(j)];
            gt[size_t(j)] = gr[size_t(p)] * local + gt[size_t(p)];
        }
    }
    std::vector<Eigen::Matrix<float, 3, 4>> A(static_cast<size_t>(J));
    for (int j = 0; j < J; ++j) {
        A[size_t(j)].leftCols<3>() = gr[size_t(j)];
        A[size_t(j)].col(3) = gt[size_t(j)] - gr[size_t(j)] * joints.row(j).transpose();
    }
    for (Eigen::Index v = 0; v < V; ++v) {
        Eigen::Matrix<float, 3, 4> T = Eigen::Matrix<float, 3, 4>::Zero();
        for (int j = 0; j < J; ++j) {
            const float w = m_weights(v, j);
            if (w != 0.0f)
                T += w * A[size_t(j)];
        }
        const Eigen::Vector3f p = out.row(v).transpose();
        out.row(v) = (T.leftCols<3>() * p + T.col(3)).transpose();
    }
}

}  // namespace ls
