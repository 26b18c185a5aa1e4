// The token rule (core/model/tokenpick.h), torch-free: nucleus first, then an exact draw from it
// with per-code noise fixed by the seed.
#include <gtest/gtest.h>

#include "core/model/tokenpick.h"

using namespace ls;

TEST(PickToken, DrawsExactlyFromTheNucleusAndStaysPutUnderSmallMoves) {
    const float p[4] = {0.1f, 0.6f, 0.25f, 0.05f};
    const float moved[4] = {0.12f, 0.57f, 0.26f, 0.05f};
    int ones = 0, same = 0;
    const int n = 4000;
    for (int s = 0; s < n; ++s) {
        EXPECT_EQ(pickToken(p, 4, 0.5, uint64_t(s)), 1);  // nucleus {1}
        const int c = pickToken(p, 4, 0.8, uint64_t(s));  // nucleus {1, 2}
        ASSERT_TRUE(c == 1 || c == 2) << c;
        ones += c == 1;
        same += pickToken(p, 4, 1.0, uint64_t(s)) == pickToken(moved, 4, 1.0, uint64_t(s));
    }
    EXPECT_NEAR(double(ones) / n, 0.6 / 0.85, 0.03);
    EXPECT_GE(double(same) / n, 0.95);  // total variation 0.03: a draw rarely changes
    EXPECT_EQ(pickToken(p, 4, 0.8, 9), pickToken(p, 4, 0.8, 9));
}

TEST(PickToken, EdgeCases) {
    const float one[1] = {1.0f};
    EXPECT_EQ(pickToken(one, 1, 0.9, 3), 0);
    // top-p 0: the nucleus is the most probable code alone.
    const float p[3] = {0.2f, 0.3f, 0.5f};
    for (uint64_t s = 0; s < 100; ++s)
        EXPECT_EQ(pickToken(p, 3, 0.0, s), 2);
    // Codes of probability 0 are never drawn, even inside the nucleus.
    const float holes[4] = {0.0f, 0.5f, 0.0f, 0.5f};
    for (uint64_t s = 0; s < 200; ++s) {
        const int c = pickToken(holes, 4, 1.0, s);
        EXPECT_TRUE(c == 1 || c == 3) << c;
    }
    // Equal probabilities are split evenly by the noise.
    const float flat[2] = {0.5f, 0.5f};
    int zeros = 0;
    for (uint64_t s = 0; s < 4000; ++s)
        zeros += pickToken(flat, 2, 1.0, s) == 0;
    EXPECT_NEAR(zeros / 4000.0, 0.5, 0.03);
}
