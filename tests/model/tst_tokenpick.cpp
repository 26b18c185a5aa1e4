// The token rule (core/model/tokenpick.h), torch-free: nucleus first, then an exact draw from it
// with per-code noise fixed by the seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "core/base/rng.h"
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

// The nucleus is sorted only as far as it reaches: the picks are those of a full stable sort
// (ties to the lower id), over peaked and flat distributions, with ties, on 1024 codes.
TEST(PickToken, SortingOnlyTheNucleusPicksAsAFullSort) {
    const auto fullSort = [](const std::vector<float>& p, double topP, uint64_t seed) {
        std::vector<int> order(p.size());
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return p[a] > p[b]; });
        int best = order.front();
        double bestKey = -std::numeric_limits<double>::infinity(), mass = 0;
        for (int c : order) {
            if (p[size_t(c)] > 0.0f) {
                const double u =
                    std::clamp(Rng(mixSeed(seed, uint64_t(c))).uniform(), 1e-300, 1.0 - 1e-16);
                const double key = std::log(double(p[size_t(c)])) - std::log(-std::log(u));
                if (key > bestKey || (key == bestKey && c < best)) {
                    bestKey = key;
                    best = c;
                }
            }
            mass += p[size_t(c)];
            if (mass >= topP)
                break;
        }
        return best;
    };
    Rng rng(5);
    for (int trial = 0; trial < 60; ++trial) {
        const int k = trial % 3 == 0 ? 1024 : trial % 3 == 1 ? 256 : 7;
        const double sharpness = 0.5 + 0.25 * (trial % 20);
        std::vector<float> p(static_cast<size_t>(k));
        double sum = 0;
        for (int c = 0; c < k; ++c) {
            // Every fourth trial rounds to few levels, so probabilities tie.
            double v = std::exp(sharpness * 4.0 * rng.uniform());
            if (trial % 4 == 0)
                v = std::round(v);
            sum += (p[size_t(c)] = float(v));
        }
        for (float& v : p)
            v = float(v / sum);
        for (double topP : {0.0, 0.5, 0.9, 1.0})
            for (uint64_t s = 0; s < 5; ++s)
                ASSERT_EQ(pickToken(p.data(), k, topP, s), fullSort(p, topP, s))
                    << "trial " << trial << ", top-p " << topP << ", seed " << s;
    }
}

// A factored code's head and face probabilities are the marginals of the window's distribution
// (an outer product of a head and a face distribution gives them back); one codebook: p[code].
TEST(PickToken, CodeMarginalsOfAFactoredDistribution) {
    const std::vector<float> head = {0.5f, 0.3f, 0.2f}, face = {0.6f, 0.4f};
    std::vector<float> p;
    for (float h : head)
        for (float f : face)
            p.push_back(h * f);
    for (int code = 0; code < 6; ++code) {
        const CodeMarginals m = codeMarginals(p.data(), 6, 2, code);
        EXPECT_NEAR(m.head, head[size_t(code / 2)], 1e-6) << code;
        EXPECT_NEAR(m.face, face[size_t(code % 2)], 1e-6) << code;
    }
    const CodeMarginals one = codeMarginals(p.data(), 6, 0, 3);
    EXPECT_FLOAT_EQ(float(one.head), p[3]);
    EXPECT_FLOAT_EQ(float(one.face), p[3]);
    EXPECT_EQ(codeMarginals(p.data(), 6, 2, 6).head, 0.0) << "out of range";
    EXPECT_EQ(codeMarginals(p.data(), 6, 2, -1).face, 0.0);
}
