#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/base/rng.h"
#include "core/face/proxyhead.h"

namespace ls {
namespace {

const ProxyHead& head() {
    static const ProxyHead h;
    return h;
}

std::vector<float> zeroFrame() {
    return std::vector<float>(kMotionDims, 0.0f);
}

Vertices posed(const std::vector<float>& frame) {
    Vertices v;
    head().pose(frame.data(), v);
    return v;
}

Vertices landmarksOf(const Vertices& v) {
    return surfacePositions(v, head().triangles(), head().landmarks());
}

TEST(ProxyHead, MeshIsWellFormed) {
    const ProxyHead& h = head();
    EXPECT_GE(h.vertexCount(), 2000);
    EXPECT_LE(h.vertexCount(), 20000);
    EXPECT_EQ(h.neutral().rows(), h.vertexCount());
    EXPECT_EQ(h.vertexColors().rows(), h.vertexCount());
    EXPECT_EQ(int(h.parts().size()), h.vertexCount());
    ASSERT_GT(h.triangles().rows(), 0);
    EXPECT_GE(h.triangles().minCoeff(), 0);
    EXPECT_LT(h.triangles().maxCoeff(), h.vertexCount());
    EXPECT_GE(h.vertexColors().minCoeff(), 0.0f);
    EXPECT_LE(h.vertexColors().maxCoeff(), 1.0f);
    ASSERT_EQ(h.landmarks().size(), size_t(kLandmarkCount));
    for (const SurfacePoint& p : h.landmarks()) {
        EXPECT_GE(p.triangle, 0);
        EXPECT_LT(p.triangle, h.triangles().rows());
        EXPECT_NEAR(p.weights[0] + p.weights[1] + p.weights[2], 1.0f, 1e-6f);
    }
    // Every part the brief asks for is present.
    for (ProxyHead::Part part :
         {ProxyHead::Part::Skin, ProxyHead::Part::Eyeball, ProxyHead::Part::UpperLid,
          ProxyHead::Part::LowerLid, ProxyHead::Part::MouthInterior, ProxyHead::Part::Teeth})
        EXPECT_NE(std::find(h.parts().begin(), h.parts().end(), part), h.parts().end());
    // Normals are unit length and face outwards on the face (the nose tip points at +z).
    const Vertices n = vertexNormals(h.neutral(), h.triangles());
    for (Eigen::Index i = 0; i < n.rows(); i += 97)
        EXPECT_NEAR(n.row(i).norm(), 1.0f, 1e-4f);
    const Vertices lm = landmarksOf(h.neutral());
    const Vertices lmNormals = vertexNormals(h.neutral(), h.triangles());
    const int tipVertex = h.triangles()(h.landmarks()[landmark::kNoseTip].triangle, 0);
    EXPECT_GT(lmNormals(tipVertex, 2), 0.5f);
}

TEST(ProxyHead, NeutralIsSymmetricAndProportioned) {
    const Vertices& v = head().neutral();
    // Mirror symmetry about x = 0 (sampled).
    for (Eigen::Index i = 0; i < v.rows(); i += 53) {
        const Eigen::RowVector3f m(-v(i, 0), v(i, 1), v(i, 2));
        float best = 1e9f;
        for (Eigen::Index j = 0; j < v.rows(); ++j)
            best = std::min(best, (v.row(j) - m).norm());
        EXPECT_LT(best, 1e-5f) << "vertex " << i;
    }
    const Vertices lm = landmarksOf(v);
    using namespace landmark;
    // Landmark pairs mirror each other.
    EXPECT_NEAR(lm(kRightEyeOuter, 0), -lm(kLeftEyeOuter, 0), 1e-5f);
    EXPECT_NEAR(lm(kMouthRightCorner, 0), -lm(kMouthLeftCorner, 0), 1e-5f);
    EXPECT_NEAR(lm(kRightEyeOuter, 1), lm(kLeftEyeOuter, 1), 1e-5f);
    // Image-left landmarks sit at negative x (the subject's right).
    EXPECT_LT(lm(kRightEyeOuter, 0), lm(kRightEyeInner, 0));
    EXPECT_LT(lm(kRightEyeInner, 0), lm(kLeftEyeInner, 0));
    EXPECT_LT(lm(kLeftEyeInner, 0), lm(kLeftEyeOuter, 0));
    EXPECT_LT(lm(0, 0), lm(16, 0));
    // Vertical order: brows above eyes above nose tip above mouth above chin.
    EXPECT_GT(lm(19, 1), lm(37, 1));
    EXPECT_GT(lm(37, 1), lm(kNoseTip, 1));
    EXPECT_GT(lm(kNoseTip, 1), lm(kUpperLipMid, 1));
    EXPECT_GT(lm(kUpperLipMid, 1), lm(kLowerLipMid, 1));
    EXPECT_GT(lm(kLowerLipMid, 1), lm(kChin, 1));
    // The nose tip is the frontmost landmark.
    for (int i = 0; i < kLandmarkCount; ++i)
        EXPECT_LE(lm(i, 2), lm(kNoseTip, 2) + 1e-6f) << "landmark " << i;
    // The closed mouth: inner lip points coincide.
    EXPECT_NEAR((lm.row(kUpperLipInnerMid) - lm.row(kLowerLipInnerMid)).norm(), 0.0f, 1e-6f);
    // About five eye widths across the head.
    const float eyeWidth = lm(kRightEyeInner, 0) - lm(kRightEyeOuter, 0);
    const float headWidth = v.col(0).maxCoeff() - v.col(0).minCoeff();
    EXPECT_GT(headWidth / eyeWidth, 4.0f);
    EXPECT_LT(headWidth / eyeWidth, 7.5f);
}

TEST(ProxyHead, ZeroParametersGiveTheTemplate) {
    const Vertices v = posed(zeroFrame());
    EXPECT_EQ(v.rows(), head().neutral().rows());
    EXPECT_EQ((v - head().neutral()).cwiseAbs().maxCoeff(), 0.0f);
}

TEST(ProxyHead, JawRotationMovesOnlyTheLowerFace) {
    std::vector<float> f = zeroFrame();
    f[kJawOffset] = 0.2f;  // opens the mouth
    const Vertices v = posed(f);
    const Vertices& n = head().neutral();
    const float noseTipY = landmarksOf(n)(landmark::kNoseTip, 1);
    for (Eigen::Index i = 0; i < n.rows(); ++i) {
        const float d = (v.row(i) - n.row(i)).norm();
        if (n(i, 1) > noseTipY || head().parts()[size_t(i)] == ProxyHead::Part::Eyeball) {
            EXPECT_EQ(d, 0.0f) << "vertex " << i << " above the nose moved";
        }
        if (n(i, 2) < -0.03f) {
            EXPECT_EQ(d, 0.0f) << "vertex " << i << " at the back of the head moved";
        }
    }
    const Vertices a = landmarksOf(n), b = landmarksOf(v);
    using namespace landmark;
    EXPECT_LT(b(kChin, 1), a(kChin, 1) - 0.01f);  // the chin drops
    EXPECT_LT(b(kLowerLipMid, 1), a(kLowerLipMid, 1) - 0.008f);
    EXPECT_LT((b.row(kUpperLipMid) - a.row(kUpperLipMid)).norm(), 1e-6f);
    EXPECT_GT(b(kUpperLipInnerMid, 1) - b(kLowerLipInnerMid, 1), 0.008f);  // the mouth opens
    // Skinning weights fall off smoothly: some cheek vertices move partly.
    const Eigen::VectorXf& w = head().jawWeights();
    int partial = 0;
    for (Eigen::Index i = 0; i < w.size(); ++i)
        partial += w(i) > 0.1f && w(i) < 0.9f;
    EXPECT_GT(partial, 50);
}

TEST(ProxyHead, BlendshapesAreLinear) {
    Rng rng(3);
    std::vector<float> a = zeroFrame(), b = zeroFrame(), ab = zeroFrame();
    for (int k = 0; k < kExpressionDims; ++k) {
        a[size_t(k)] = float(rng.uniform(-1, 1));
        b[size_t(k)] = float(rng.uniform(-1, 1));
        ab[size_t(k)] = 0.7f * a[size_t(k)] - 1.3f * b[size_t(k)];
    }
    const Vertices& n = head().neutral();
    const Vertices da = posed(a) - n, db = posed(b) - n, dab = posed(ab) - n;
    EXPECT_LT((dab - (0.7f * da - 1.3f * db)).cwiseAbs().maxCoeff(), 2e-6f);
    // Every component does something, and none tears the mesh far from the rest pose.
    for (int k = 0; k < kExpressionDims; ++k) {
        const float mx = head().blendshape(k).rowwise().norm().maxCoeff();
        EXPECT_GT(mx, 2e-4f) << "component " << k;
        EXPECT_LT(mx, k < 5 ? 0.015f : 0.003f) << "component " << k;
    }
}

TEST(ProxyHead, ExpressionMeaningsAndSigns) {
    using namespace landmark;
    const Vertices rest = landmarksOf(head().neutral());
    auto with = [&](int k, float value) {
        std::vector<float> f = zeroFrame();
        f[size_t(k)] = value;
        return landmarksOf(posed(f));
    };
    // 0 mouth open: the lips part.
    const Vertices open = with(0, 1.0f);
    EXPECT_GT(open(kUpperLipInnerMid, 1) - open(kLowerLipInnerMid, 1), 0.008f);
    // 1 smile: corners up (and a frown for negative values).
    const Vertices smile = with(1, 1.0f), frown = with(1, -1.0f);
    EXPECT_GT(smile(kMouthLeftCorner, 1), rest(kMouthLeftCorner, 1) + 0.003f);
    EXPECT_GT(smile(kMouthRightCorner, 1), rest(kMouthRightCorner, 1) + 0.003f);
    EXPECT_LT(frown(kMouthLeftCorner, 1), rest(kMouthLeftCorner, 1) - 0.003f);
    EXPECT_GT(smile(kMouthLeftCorner, 0) - smile(kMouthRightCorner, 0),
              rest(kMouthLeftCorner, 0) - rest(kMouthRightCorner, 0));  // wider
    // 2 brow raise.
    const Vertices brow = with(2, 1.0f);
    EXPECT_GT(brow(19, 1), rest(19, 1) + 0.004f);
    EXPECT_GT(brow(24, 1), rest(24, 1) + 0.004f);
    // 3 blink: 1.5 closes the eyes (upper lid reaches the lower lid).
    const Vertices blink = with(3, 1.5f);
    EXPECT_GT(rest(37, 1) - rest(41, 1), 0.005f);
    EXPECT_LT(std::fabs(blink(37, 1) - blink(41, 1)), 0.0015f);
    EXPECT_LT(std::fabs(blink(44, 1) - blink(46, 1)), 0.0015f);
    // 4 lip press: the lips thin (vermilion borders move towards the mouth line).
    const Vertices press = with(4, 1.0f);
    EXPECT_LT(press(kUpperLipMid, 1) - press(kLowerLipMid, 1),
              rest(kUpperLipMid, 1) - rest(kLowerLipMid, 1) - 0.002f);
}

TEST(ProxyHead, HeadRotationFollowsFlameConventions) {
    using namespace landmark;
    const Vertices rest = landmarksOf(head().neutral());
    std::vector<float> f = zeroFrame();
    f[kRotationOffset] = 0.2f;  // pitch > 0: nod down
    const Vertices nod = landmarksOf(posed(f));
    EXPECT_LT(nod(kNoseTip, 1), rest(kNoseTip, 1) - 0.005f);
    EXPECT_LT(nod(kChin, 2), rest(kChin, 2));
    f = zeroFrame();
    f[kRotationOffset + 1] = 0.3f;  // yaw > 0: turns to the subject's left (+x)
    const Vertices turn = landmarksOf(posed(f));
    EXPECT_GT(turn(kNoseTip, 0), rest(kNoseTip, 0) + 0.01f);
    // The bottom of the neck stays with the body.
    f = zeroFrame();
    f[kRotationOffset] = 0.3f;
    const Vertices v = posed(f);
    const Vertices& n = head().neutral();
    for (Eigen::Index i = 0; i < n.rows(); ++i)
        if (n(i, 1) < -0.17f) {
            EXPECT_EQ((v.row(i) - n.row(i)).norm(), 0.0f);
        }
}

TEST(FaceModel, SurfacePositionsInterpolate) {
    Vertices v(3, 3);
    v << 0, 0, 0, 1, 0, 0, 0, 2, 0;
    Triangles t(1, 3);
    t << 0, 1, 2;
    const Vertices p = surfacePositions(v, t, {SurfacePoint{0, {0.5f, 0.25f, 0.25f}}});
    EXPECT_FLOAT_EQ(p(0, 0), 0.25f);
    EXPECT_FLOAT_EQ(p(0, 1), 0.5f);
    const Vertices n = vertexNormals(v, t);
    EXPECT_FLOAT_EQ(n(0, 2), 1.0f);  // counter-clockwise seen from +z
}

}  // namespace
}  // namespace ls
