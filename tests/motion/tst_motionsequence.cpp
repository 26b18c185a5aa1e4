#include <gtest/gtest.h>

#include <cmath>

#include "core/base/npz.h"
#include "core/base/rng.h"
#include "core/motion/motionsequence.h"
#include "core/motion/normstats.h"
#include "core/motion/smoothing.h"
#include "tests/testutil.h"

using namespace ls;

TEST(MotionSequence, AccessorsFollowTheColumnLayout) {
    MotionSequence m(3);
    for (int c = 0; c < kMotionDims; ++c)
        m.data()(1, c) = float(c);
    EXPECT_EQ(m.frames(), 3);
    EXPECT_DOUBLE_EQ(m.durationSeconds(), 0.1);
    EXPECT_EQ(m.expression(1)(49), 49.0f);
    EXPECT_EQ(m.globalRotation(1), Eigen::Vector3f(50, 51, 52));
    EXPECT_EQ(m.jaw(1), Eigen::Vector3f(53, 54, 55));
    EXPECT_EQ(m.slice(1, 10).frames(), 2);
    EXPECT_TRUE(m.slice(0, 1).checkFinite("m").ok());
    m.data()(2, 7) = std::nanf("");
    auto s = m.checkFinite("take.json");
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().message, "take.json: frame 2, column 7: value is not finite");
    EXPECT_FALSE(MotionSequence::fromValues(std::vector<float>(57), 30, "x").ok());
}

TEST(MotionSequence, EulerAnglesRoundTripAndPitchIsTheNodAxis) {
    Rng rng(3);
    for (int i = 0; i < 200; ++i) {
        EulerAngles e{rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6)};
        const EulerAngles back = axisAngleToEuler(eulerToAxisAngle(e));
        EXPECT_NEAR(back.pitch, e.pitch, 1e-5);
        EXPECT_NEAR(back.yaw, e.yaw, 1e-5);
        EXPECT_NEAR(back.roll, e.roll, 1e-5);
    }
    MotionSequence m(2);
    m.data().block<1, 3>(1, kRotationOffset) = Eigen::RowVector3f(0.2f, 0, 0);
    const auto pitch = m.pitchSeries();
    EXPECT_NEAR(pitch[0], 0.0, 1e-9);
    EXPECT_NEAR(pitch[1], 0.2, 1e-6);
}

TEST(NormStats, TrueMeanAndStdAndInverse) {
    std::vector<float> rows = {1, 10, 3, 10, 5, 10};  // 3 rows x 2 dims
    const NormStats s = NormStats::compute(rows, 2);
    EXPECT_NEAR(s.mean[0], 3.0f, 1e-6);
    EXPECT_NEAR(s.std[0], std::sqrt(8.0f / 3.0f), 1e-5);
    EXPECT_NEAR(s.std[1], 1e-6f, 1e-9);  // constant column: floored, never zero
    std::vector<float> copy = rows;
    s.normalize(copy);
    EXPECT_NEAR(copy[0], (1 - 3) / std::sqrt(8.0f / 3.0f), 1e-5);
    s.denormalize(copy);
    for (size_t i = 0; i < rows.size(); ++i)
        EXPECT_NEAR(copy[i], rows[i], 1e-4);
}

TEST(NormStats, ReadsTheReferenceStatsFile) {
    const std::string dir = test::scratchDir("refstats");
    NpzArchive a;
    a["body_mean_X"] = NpyArray::fromFloats({1, 1, 184}, std::vector<float>(184, 1.0f));
    a["body_std_X"] = NpyArray::fromFloats({1, 1, 184}, std::vector<float>(184, 2.0f));
    a["body_mean_Y"] = NpyArray::fromFloats({56}, std::vector<float>(56, 3.0f));
    a["body_std_Y"] = NpyArray::fromDoubles({56}, std::vector<double>(56, 4.0));
    a["body_mean_audio"] = NpyArray::fromFloats({1, 128}, std::vector<float>(128, 5.0f));
    a["body_std_audio"] = NpyArray::fromFloats({1, 128}, std::vector<float>(128, 6.0f));
    ASSERT_TRUE(writeNpz(dir + "/conan_preprocess_core.npz", a).ok());
    auto stats = readReferenceStats(dir + "/conan_preprocess_core.npz");
    ASSERT_TRUE(stats.ok()) << stats.error().message;
    EXPECT_EQ(stats->speaker.dims(), 56);
    EXPECT_EQ(stats->listener.std[3], 4.0f);
    EXPECT_EQ(stats->audio.dims(), 128);
    a.erase("body_std_Y");
    ASSERT_TRUE(writeNpz(dir + "/broken.npz", a).ok());
    auto broken = readReferenceStats(dir + "/broken.npz");
    ASSERT_FALSE(broken.ok());
    EXPECT_NE(broken.error().message.find("body_std_Y"), std::string::npos);
}

TEST(Smoothing, BilateralKeepsConstantsAndReducesJitter) {
    MotionSequence m(100);
    Rng rng(5);
    for (int t = 0; t < 100; ++t) {
        m.data()(t, 0) = 0.7f;
        m.data()(t, 1) = float(rng.normal(0.0, 0.1));
    }
    const MotionSequence s = bilateralSmooth(m);
    EXPECT_EQ(s.frames(), 100);
    double rawVar = 0, smoothVar = 0;
    for (int t = 1; t < 100; ++t) {
        EXPECT_NEAR(s.data()(t, 0), 0.7f, 1e-6);
        rawVar += std::pow(m.data()(t, 1) - m.data()(t - 1, 1), 2);
        smoothVar += std::pow(s.data()(t, 1) - s.data()(t - 1, 1), 2);
    }
    EXPECT_LT(smoothVar, 0.3 * rawVar);
}

TEST(MotionSequence, ResampledKeepsDurationAndInterpolates) {
    MotionSequence m(25, 25.0);  // 1 s at 25 fps, a ramp in column 0
    for (int t = 0; t < 25; ++t)
        m.data()(t, 0) = float(t);
    const MotionSequence r = m.resampled(30.0);
    EXPECT_EQ(r.frames(), 30);
    EXPECT_DOUBLE_EQ(r.fps(), 30.0);
    EXPECT_FLOAT_EQ(r.data()(0, 0), 0.0f);
    EXPECT_NEAR(r.data()(6, 0), 5.0f, 1e-5);  // 0.2 s = input frame 5
    EXPECT_NEAR(r.data()(3, 0), 2.5f, 1e-5);  // between frames 2 and 3
    EXPECT_FLOAT_EQ(r.data()(29, 0), 24.0f);  // clamped at the end
    EXPECT_EQ(m.resampled(25.0).data(), m.data());
}

TEST(MotionSequence, HeldToCutsOrHoldsTheLastFrame) {
    MotionSequence m(3, 25.0);
    for (int t = 0; t < 3; ++t)
        m.data()(t, 50) = float(t + 1);
    const MotionSequence longer = m.heldTo(5);
    ASSERT_EQ(longer.frames(), 5);
    EXPECT_EQ(longer.fps(), 25.0);
    EXPECT_EQ(longer.data()(2, 50), 3.0f);
    EXPECT_EQ(longer.data()(4, 50), 3.0f);
    EXPECT_EQ(m.heldTo(2).frames(), 2);
    EXPECT_EQ(m.heldTo(2).data()(1, 50), 2.0f);
    EXPECT_EQ(m.heldTo(3).data(), m.data());
    EXPECT_TRUE(MotionSequence().heldTo(4).data().isZero());
}
