#include <gtest/gtest.h>

#include <cmath>

#include "core/base/rng.h"
#include "core/metrics/synchrony.h"

using namespace ls;

TEST(Synchrony, PearsonBasics) {
    EXPECT_NEAR(pearson({1, 2, 3}, {2, 4, 6}), 1.0, 1e-12);
    EXPECT_NEAR(pearson({1, 2, 3}, {3, 2, 1}), -1.0, 1e-12);
    EXPECT_EQ(pearson({1, 1, 1}, {1, 2, 3}), 0.0);
    EXPECT_EQ(pearson({}, {}), 0.0);
}

TEST(Synchrony, TlccPeaksAtTheDelay) {
    Rng rng(1);
    std::vector<double> leader(2000), follower(2000, 0.0);
    for (double& v : leader)
        v = rng.normal();
    for (size_t t = 17; t < leader.size(); ++t)
        follower[t] = leader[t - 17] + 0.3 * rng.normal();
    const std::vector<double> curve = tlcc(leader, follower, 60);
    ASSERT_EQ(curve.size(), 61u);
    EXPECT_EQ(peakLag(curve), 17);
    EXPECT_GT(curve[17], 0.9);
    EXPECT_LT(std::fabs(curve[0]), 0.1);
    EXPECT_EQ(peakLag({}), -1);
}

TEST(Synchrony, MeanL2) {
    EXPECT_DOUBLE_EQ(meanL2({0, 0, 3, 4}, {0, 0, 0, 0}, 2), 2.5);  // rows: 0 and 5
}
