#include <gtest/gtest.h>

#include <cmath>

#include "core/motion/adjustment.h"

namespace ls {
namespace {

MotionSequence wavy(int frames) {
    MotionSequence m(frames);
    for (int t = 0; t < frames; ++t)
        for (int c = 0; c < kMotionDims; ++c)
            m.data()(t, c) = float(0.2 * std::sin(0.9 * t + c) + 0.05 * c / kMotionDims);
    return m;
}

double variation(const MotionSequence& m, int c, int lo, int hi) {
    double acc = 0;
    for (int t = lo + 1; t < hi; ++t)
        acc += std::abs(double(m.data()(t, c)) - double(m.data()(t - 1, c)));
    return acc / (hi - lo - 1);
}

TEST(MotionAdjustment, WeightIsOneInsideAndFadesOverTheEdges) {
    MotionAdjustment a;
    a.begin = 10;
    a.end = 20;
    a.edgeFrames = 4;
    EXPECT_EQ(a.weight(10), 1.0);
    EXPECT_EQ(a.weight(19), 1.0);
    EXPECT_EQ(a.weight(5), 0.0);
    EXPECT_EQ(a.weight(24), 0.0);
    for (int d = 1; d < 4; ++d) {
        EXPECT_GT(a.weight(10 - d), a.weight(10 - d - 1));
        EXPECT_DOUBLE_EQ(a.weight(10 - d), a.weight(19 + d));
    }
    a.edgeFrames = 0;
    EXPECT_EQ(a.weight(9), 0.0);
    EXPECT_EQ(a.weight(20), 0.0);
}

TEST(MotionAdjustment, GainsScaleTheFaceAndTheHeadSeparately) {
    MotionSequence m = wavy(40);
    const MotionSequence original = m;
    MotionAdjustment a;
    a.begin = 10;
    a.end = 30;
    a.expressionGain = 2.0;
    a.rotationGain = 0.0;
    applyAdjustments(m, {a});
    EXPECT_FLOAT_EQ(m.data()(15, 3), 2.0f * original.data()(15, 3));
    EXPECT_FLOAT_EQ(m.data()(15, kJawOffset), 2.0f * original.data()(15, kJawOffset));
    EXPECT_EQ(m.data()(15, kRotationOffset + 1), 0.0f);
    EXPECT_TRUE(m.data().row(0) == original.data().row(0));
    EXPECT_TRUE(m.data().row(39) == original.data().row(39));
}

TEST(MotionAdjustment, SmoothingCalmsTheRangeOnly) {
    MotionSequence m = wavy(60);
    const MotionSequence original = m;
    MotionAdjustment a;
    a.begin = 20;
    a.end = 40;
    a.smoothingFrames = 3;
    a.edgeFrames = 5;
    applyAdjustments(m, {a});
    EXPECT_LT(variation(m, 7, 20, 40), 0.3 * variation(original, 7, 20, 40));
    for (int t : {0, 14, 45, 59})
        EXPECT_TRUE(m.data().row(t) == original.data().row(t)) << t;
}

TEST(MotionAdjustment, CheckNamesTheField) {
    MotionAdjustment a;
    a.begin = 5;
    a.end = 10;
    EXPECT_TRUE(checkAdjustment(a, 20, "x").ok());
    a.end = 30;
    EXPECT_NE(checkAdjustment(a, 20, "x").error().message.find("x: frames"), std::string::npos);
    a.end = 10;
    a.rotationGain = std::nan("");
    EXPECT_NE(checkAdjustment(a, 20, "x").error().message.find("rotation_gain"), std::string::npos);
    a.rotationGain = 1;
    a.smoothingFrames = 99;
    EXPECT_NE(checkAdjustment(a, 20, "x").error().message.find("smoothing_frames"),
              std::string::npos);
    a.smoothingFrames = 0;
    a.edgeFrames = -1;
    EXPECT_NE(checkAdjustment(a, 20, "x").error().message.find("edge_frames"), std::string::npos);
}

}  // namespace
}  // namespace ls
