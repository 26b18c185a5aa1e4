#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "core/base/npz.h"
#include "core/face/facemeasures.h"
#include "core/face/flamemodel.h"
#include "tests/flametestutil.h"
#include "tests/testutil.h"

namespace ls {
namespace {

using test::kE;
using test::kJ;
using test::kS;
using test::kV;
using test::tinyFlame;

std::unique_ptr<FlameModel> load(const NpzArchive& a) {
    auto m = FlameModel::fromArchive(a, "tiny.npz");
    EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().message);
    return m.ok() ? std::move(m).value() : nullptr;
}

Vertices poseOf(const FlameModel& m, const std::vector<float>& f) {
    Vertices v;
    m.pose(f.data(), v);
    return v;
}

TEST(FlameModel, LoadsAGeneratedFileAndZeroGivesTheTemplate) {
    const std::string dir = test::scratchDir("flame_load");
    ASSERT_TRUE(writeNpz(dir + "/tiny_flame.npz", tinyFlame()).ok());
    auto m = FlameModel::load(dir + "/tiny_flame.npz");
    ASSERT_TRUE(m.ok()) << m.error().message;
    EXPECT_EQ((*m)->name(), "flame:tiny_flame.npz");
    EXPECT_EQ((*m)->vertexCount(), kV);
    EXPECT_EQ((*m)->triangles().rows(), 6);
    EXPECT_EQ((*m)->jointCount(), kJ);
    EXPECT_EQ((*m)->shapeComponents(), kS);
    EXPECT_EQ((*m)->expressionComponents(), 50);
    EXPECT_TRUE((*m)->landmarks().empty());
    const Vertices v = poseOf(**m, std::vector<float>(kMotionDims, 0.0f));
    EXPECT_EQ((v - (*m)->neutral()).cwiseAbs().maxCoeff(), 0.0f);
}

TEST(FlameModel, ExpressionIsLinearAndUsesTheColumnsAfterTheShapeComponents) {
    auto m = load(tinyFlame());
    ASSERT_TRUE(m);
    std::vector<float> f(kMotionDims, 0.0f);
    f[0] = 2.0f;
    f[1] = -1.0f;
    const Vertices v = poseOf(*m, f);
    // Expression 0 moves every vertex +2 cm in y; expression 1 moves vertex k by -2k cm in x.
    // The joints move with the shaped vertices, so the skinning leaves the offsets intact.
    for (int i = 0; i < kV; ++i) {
        EXPECT_NEAR(v(i, 1) - m->neutral()(i, 1), 0.02f, 1e-6f);
        EXPECT_NEAR(v(i, 0) - m->neutral()(i, 0), -0.02f * float(i), 1e-6f);
        EXPECT_NEAR(v(i, 2) - m->neutral()(i, 2), 0.0f, 1e-6f);
    }
}

TEST(FlameModel, JawRotatesAboutTheRegressedJointWithPoseCorrectives) {
    auto m = load(tinyFlame());
    ASSERT_TRUE(m);
    std::vector<float> f(kMotionDims, 0.0f);
    const float angle = 0.3f;
    f[kJawOffset] = angle;
    const Vertices v = poseOf(*m, f);
    const Vertices& n = m->neutral();
    const Eigen::Vector3f joint = 0.5f * (n.row(2) + n.row(3)).transpose();
    const Eigen::Matrix3f r = Eigen::AngleAxisf(angle, Eigen::Vector3f::UnitX()).toRotationMatrix();
    for (int i : {4, 5}) {
        const Eigen::Vector3f expect = r * (n.row(i).transpose() - joint) + joint;
        EXPECT_LT((v.row(i).transpose() - expect).norm(), 1e-6f) << "vertex " << i;
    }
    // Root and neck vertices stay, except vertex 0's pose corrective: 0.5 * (cos a - 1) in z.
    for (int i : {1, 2, 3, 6})
        EXPECT_LT((v.row(i) - n.row(i)).norm(), 1e-6f);
    EXPECT_NEAR(v(0, 2) - n(0, 2), 0.5f * (std::cos(angle) - 1.0f), 1e-6f);
    // Vertex 7 blends the rest and the jaw transform half and half.
    const Eigen::Vector3f jawPos = r * (n.row(7).transpose() - joint) + joint;
    EXPECT_LT((v.row(7).transpose() - 0.5f * (jawPos + n.row(7).transpose())).norm(), 1e-6f);
}

TEST(FlameModel, GlobalRotationTurnsTheWholeHeadAboutTheRoot) {
    auto m = load(tinyFlame());
    ASSERT_TRUE(m);
    std::vector<float> f(kMotionDims, 0.0f);
    f[kRotationOffset + 1] = 0.4f;
    const Vertices v = poseOf(*m, f);
    const Vertices& n = m->neutral();
    const Eigen::Vector3f root = n.row(0).transpose();
    const Eigen::Matrix3f r = Eigen::AngleAxisf(0.4f, Eigen::Vector3f::UnitY()).toRotationMatrix();
    for (int i = 0; i < kV; ++i) {
        const Eigen::Vector3f expect = r * (n.row(i).transpose() - root) + root;
        EXPECT_LT((v.row(i).transpose() - expect).norm(), 1e-6f) << "vertex " << i;
    }
}

TEST(FlameModel, InfersTheShapeCountAndReadsLandmarks) {
    NpzArchive a = tinyFlame();
    a.erase("num_shape");
    // K = 55 <= 100: no shape components inferred, all 55 are expression (50 used).
    auto m = load(a);
    ASSERT_TRUE(m);
    EXPECT_EQ(m->shapeComponents(), 0);
    std::vector<int64_t> idx(kLandmarkCount);
    std::vector<float> bary;
    for (int i = 0; i < kLandmarkCount; ++i) {
        idx[size_t(i)] = i % 6;
        bary.insert(bary.end(), {1.0f, 0.0f, 0.0f});
    }
    a["lmk_faces_idx"] = NpyArray::fromInt64s({kLandmarkCount}, idx);
    a["lmk_bary_coords"] = NpyArray::fromFloats({kLandmarkCount, 3}, bary);
    auto withLm = load(a);
    ASSERT_TRUE(withLm);
    EXPECT_EQ(withLm->landmarks().size(), size_t(kLandmarkCount));
    MotionSequence seq(2);
    EXPECT_TRUE(landmarkSeries(*withLm, seq).ok());
    // Without the embedding, landmark measures fail with NotFound.
    auto plain = load(tinyFlame());
    auto s = lipCurvatureSeries(*plain, seq);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, ErrorCode::NotFound);
}

TEST(FlameModel, NamedErrorsForMissingKeysAndWrongShapes) {
    for (const char* key :
         {"v_template", "shapedirs", "posedirs", "J_regressor", "weights", "kintree_table", "f"}) {
        NpzArchive a = tinyFlame();
        a.erase(key);
        auto m = FlameModel::fromArchive(a, "tiny.npz");
        ASSERT_FALSE(m.ok()) << key;
        EXPECT_EQ(m.error().code, ErrorCode::NotFound) << key;
        EXPECT_NE(m.error().message.find("tiny.npz"), std::string::npos);
        EXPECT_NE(m.error().message.find(std::string("'") + key + "'"), std::string::npos)
            << m.error().message;
    }
    {
        NpzArchive a = tinyFlame();
        a["posedirs"] = NpyArray::fromFloats({kV, 3, 12}, std::vector<float>(kV * 3 * 12, 0.0f));
        auto m = FlameModel::fromArchive(a, "tiny.npz");
        ASSERT_FALSE(m.ok());
        EXPECT_EQ(m.error().code, ErrorCode::Shape);
        EXPECT_NE(m.error().message.find("'posedirs'"), std::string::npos);
        EXPECT_NE(m.error().message.find("expected shape (8, 3, 36)"), std::string::npos)
            << m.error().message;
        EXPECT_NE(m.error().message.find("found (8, 3, 12)"), std::string::npos)
            << m.error().message;
    }
    {
        NpzArchive a = tinyFlame();
        a["weights"] = NpyArray::fromFloats({kV, 4}, std::vector<float>(kV * 4, 0.0f));
        auto m = FlameModel::fromArchive(a, "tiny.npz");
        ASSERT_FALSE(m.ok());
        EXPECT_EQ(m.error().code, ErrorCode::Shape);
        EXPECT_NE(m.error().message.find("'weights'"), std::string::npos);
    }
    {
        NpzArchive a = tinyFlame();
        a["f"] = NpyArray::fromInt64s({1, 3}, {0, 1, 99});
        auto m = FlameModel::fromArchive(a, "tiny.npz");
        ASSERT_FALSE(m.ok());
        EXPECT_EQ(m.error().code, ErrorCode::Value);
        EXPECT_NE(m.error().message.find("'f'"), std::string::npos);
    }
    {
        NpzArchive a = tinyFlame();
        a.erase("lmk_bary_coords");
        a["lmk_faces_idx"] = NpyArray::fromInt64s({kLandmarkCount}, std::vector<int64_t>(68, 0));
        auto m = FlameModel::fromArchive(a, "tiny.npz");
        ASSERT_FALSE(m.ok());
        EXPECT_NE(m.error().message.find("lmk_bary_coords"), std::string::npos);
    }
    {
        auto m = FlameModel::load(test::scratchDir("flame_missing") + "/none.npz");
        ASSERT_FALSE(m.ok());
        EXPECT_NE(m.error().message.find("none.npz"), std::string::npos);
    }
}

}  // namespace
}  // namespace ls
