#include <gtest/gtest.h>

#include <cmath>

#include "core/face/facemeasures.h"
#include "core/face/proxyhead.h"

namespace ls {
namespace {

const ProxyHead& head() {
    static const ProxyHead h;
    return h;
}

Vertices mouthLandmarks(float cornerY, float upperY, float lowerY) {
    Vertices lm = Vertices::Zero(kLandmarkCount, 3);
    using namespace landmark;
    lm.row(kMouthRightCorner) << -0.025f, cornerY, 0.08f;
    lm.row(kMouthLeftCorner) << 0.025f, cornerY, 0.08f;
    lm.row(kUpperLipMid) << 0.0f, upperY, 0.09f;
    lm.row(kUpperLipInnerMid) << 0.0f, 0.5f * (upperY + lowerY) + 0.001f, 0.09f;
    lm.row(kLowerLipInnerMid) << 0.0f, 0.5f * (upperY + lowerY) - 0.001f, 0.09f;
    lm.row(kLowerLipMid) << 0.0f, lowerY, 0.09f;
    return lm;
}

TEST(LipCurvature, FormulaOnKnownLandmarks) {
    // Corners level with the mid-line: 0; 5 mm above over a 50 mm mouth: 0.1; below: -0.1.
    EXPECT_NEAR(lipCurvature(mouthLandmarks(0.0f, 0.008f, -0.008f)), 0.0, 1e-6);
    EXPECT_NEAR(lipCurvature(mouthLandmarks(0.005f, 0.008f, -0.008f)), 0.1, 1e-6);
    EXPECT_NEAR(lipCurvature(mouthLandmarks(-0.005f, 0.008f, -0.008f)), -0.1, 1e-6);
    // Scale free.
    const Vertices lm = mouthLandmarks(0.005f, 0.008f, -0.008f);
    EXPECT_NEAR(lipCurvature(2.0f * lm), 0.1, 1e-6);
    // Degenerate input does not crash.
    EXPECT_EQ(lipCurvature(Vertices::Zero(kLandmarkCount, 3)), 0.0);
    EXPECT_EQ(lipCurvature(Vertices::Zero(3, 3)), 0.0);
}

TEST(LipCurvature, SmileRaisesItAndNodsLeaveItUnchanged) {
    MotionSequence m(5, 30.0);
    m.data()(1, 1) = 1.0f;                // smile
    m.data()(2, 1) = -1.0f;               // frown
    m.data()(3, kRotationOffset) = 0.3f;  // a nod, no expression
    m.data()(4, 1) = 1.0f;                // smile while nodding and turning
    m.data()(4, kRotationOffset) = 0.25f;
    m.data()(4, kRotationOffset + 1) = -0.2f;
    auto c = lipCurvatureSeries(head(), m);
    ASSERT_TRUE(c.ok()) << c.error().message;
    ASSERT_EQ(c->size(), 5u);
    EXPECT_GT((*c)[1], (*c)[0] + 0.03);
    EXPECT_LT((*c)[2], (*c)[0] - 0.03);
    EXPECT_DOUBLE_EQ((*c)[3], (*c)[0]);
    EXPECT_DOUBLE_EQ((*c)[4], (*c)[1]);
    // More smile, more curvature (monotone over the corpus range).
    MotionSequence ramp(6, 30.0);
    for (int t = 0; t < 6; ++t)
        ramp.data()(t, 1) = -0.2f + 0.4f * float(t);
    auto r = lipCurvatureSeries(head(), ramp);
    ASSERT_TRUE(r.ok());
    for (int t = 1; t < 6; ++t)
        EXPECT_GT((*r)[size_t(t)], (*r)[size_t(t - 1)]);
}

TEST(LandmarkSeries, MatchesPosedSurfacePoints) {
    MotionSequence m(3, 30.0);
    m.data()(1, 0) = 1.0f;
    m.data()(2, kJawOffset) = 0.15f;
    m.data()(2, kRotationOffset) = 0.1f;
    auto s = landmarkSeries(head(), m);
    ASSERT_TRUE(s.ok());
    ASSERT_EQ(s->rows(), 3);
    ASSERT_EQ(s->cols(), kLandmarkCount * 3);
    for (int t = 0; t < 3; ++t) {
        const Vertices lm =
            surfacePositions(head().pose(m, t), head().triangles(), head().landmarks());
        for (int i = 0; i < kLandmarkCount; ++i)
            for (int k = 0; k < 3; ++k)
                EXPECT_FLOAT_EQ((*s)(t, i * 3 + k), lm(i, k));
    }
    // Frame 2's nod moves the nose tip down.
    EXPECT_LT((*s)(2, landmark::kNoseTip * 3 + 1), (*s)(0, landmark::kNoseTip * 3 + 1));
}

TEST(NodSeries, PitchAndVelocity) {
    const int n = 90;
    const double fps = 30.0, f = 1.0;
    MotionSequence m(n, fps);
    for (int t = 0; t < n; ++t) {
        EulerAngles e;
        e.pitch = 0.2 * std::sin(2 * M_PI * f * t / fps);
        m.data().block<1, 3>(t, kRotationOffset) = eulerToAxisAngle(e).transpose();
    }
    const std::vector<double> p = nodSeries(m), v = nodVelocitySeries(m);
    ASSERT_EQ(p.size(), size_t(n));
    ASSERT_EQ(v.size(), size_t(n));
    for (int t = 1; t + 1 < n; ++t) {
        EXPECT_NEAR(p[size_t(t)], 0.2 * std::sin(2 * M_PI * f * t / fps), 1e-5);
        // Central differences of a 1 Hz sine at 30 fps: within 1% of the analytic derivative.
        const double dv = 0.2 * 2 * M_PI * f * std::cos(2 * M_PI * f * t / fps);
        EXPECT_NEAR(v[size_t(t)], dv, 0.015);
    }
    EXPECT_NEAR(v[0], (p[1] - p[0]) * fps, 1e-9);
    EXPECT_NEAR(v[size_t(n - 1)], (p[size_t(n - 1)] - p[size_t(n - 2)]) * fps, 1e-9);
    // Degenerate lengths.
    EXPECT_TRUE(nodVelocitySeries(MotionSequence(0)).empty());
    EXPECT_EQ(nodVelocitySeries(MotionSequence(1)), std::vector<double>{0.0});
}

}  // namespace
TEST(ProxyHead, LandmarksAreFiniteAndOnTheFace) {
    const Vertices lm = surfacePositions(head().neutral(), head().triangles(), head().landmarks());
    ASSERT_EQ(lm.rows(), kLandmarkCount);
    ASSERT_TRUE(lm.allFinite());
    // The jaw line's ends sit near the ears, level with the face, not on the neck.
    EXPECT_NEAR(lm(0, 1), lm(16, 1), 0.01f);
    EXPECT_NEAR(lm(0, 0), -lm(16, 0), 0.01f);
}

TEST(ProxyHead, FastLandmarkPoseMatchesTheFullMesh) {
    const ProxyHead& h = head();
    MotionSequence m(3);
    for (int c = 0; c < kMotionDims; ++c)
        m.data()(1, c) = 0.05f * float((c * 37) % 11 - 5);
    m.data()(2, kJawOffset) = 0.25f;
    m.data()(2, kRotationOffset + 1) = 0.3f;
    for (int t = 0; t < m.frames(); ++t) {
        Vertices full;
        h.pose(m.data().row(t).data(), full);
        const Vertices expected = surfacePositions(full, h.triangles(), h.landmarks());
        const Vertices fast = h.poseLandmarks(m.data().row(t).data());
        ASSERT_EQ(fast.rows(), kLandmarkCount);
        EXPECT_LT((fast - expected).cwiseAbs().maxCoeff(), 1e-6f) << "frame " << t;
    }
}

}  // namespace ls
