#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/track/temporalfilter.h"

namespace ls {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(TemporalFilter, FillsGapsWithACosineEaseAndHoldsTheEnds) {
    std::vector<double> x = {9, 1, 9, 9, 9, 5, 9, 9};
    const std::vector<bool> valid = {false, true, false, false, false, true, false, false};
    fillGaps(x, valid);
    EXPECT_DOUBLE_EQ(x[0], 1.0);  // held before the first valid frame
    EXPECT_DOUBLE_EQ(x[1], 1.0);
    EXPECT_NEAR(x[3], 3.0, 1e-12);  // the middle of the ease is the mean
    EXPECT_GT(x[2], 1.0);
    EXPECT_LT(x[2], 3.0);
    EXPECT_LT(x[2] - 1.0, 3.0 - x[2]);  // slow out of the first value
    EXPECT_DOUBLE_EQ(x[5], 5.0);
    EXPECT_DOUBLE_EQ(x[6], 5.0);  // held after the last
    EXPECT_DOUBLE_EQ(x[7], 5.0);
    std::vector<double> none = {1, 2, 3};
    fillGaps(none, {false, false, false});
    EXPECT_EQ(none, (std::vector<double>{1, 2, 3}));
}

// A 2.5 Hz nod with landmark-like jitter: smoothing removes the jitter but neither delays nor
// flattens the nod.
TEST(TemporalFilter, SmoothsJitterWithoutLaggingANod) {
    const double fps = 30.0;
    std::mt19937 gen(3);
    std::normal_distribution<double> noise(0.0, 0.01);
    std::vector<double> clean(300), noisy(300);
    for (size_t t = 0; t < clean.size(); ++t) {
        const double s = t / fps;
        clean[t] = (s > 3.0 && s < 6.0) ? 0.15 * std::sin(2 * kPi * 2.5 * (s - 3.0)) : 0.0;
        noisy[t] = clean[t] + noise(gen);
    }
    const std::vector<double> y = smoothWithoutLag(noisy, SmoothingSettings{});
    ASSERT_EQ(y.size(), noisy.size());
    // Lag: the shift that best aligns the output with the clean nod.
    int bestLag = 0;
    double best = -1e9;
    for (int lag = -5; lag <= 5; ++lag) {
        double c = 0;
        for (int t = 95; t < 175; ++t)
            c += clean[size_t(t)] * y[size_t(t + lag)];
        if (c > best) {
            best = c;
            bestLag = lag;
        }
    }
    EXPECT_EQ(bestLag, 0);
    double peak = 0;
    for (int t = 95; t < 175; ++t)
        peak = std::max(peak, std::fabs(y[size_t(t)]));
    EXPECT_GT(peak, 0.9 * 0.15);
    // Jitter on the still part (first 3 s): well below the input's 0.01.
    double ss = 0;
    for (int t = 5; t < 85; ++t)
        ss += y[size_t(t)] * y[size_t(t)];
    EXPECT_LT(std::sqrt(ss / 80), 0.6 * 0.01);
}

}  // namespace
}  // namespace ls
