#include <gtest/gtest.h>

#include "core/types/tokentrack.h"

using namespace ls;

TEST(TokenEntry, EqualityComparesEveryField) {
    const TokenEntry a{12, 0.25f, false, 99, TokenOrigin::Sampled};
    EXPECT_EQ(a, a);
    TokenEntry b = a;
    b.code = 13;
    EXPECT_NE(a, b);
    b = a;
    b.probability = 0.5f;
    EXPECT_NE(a, b);
    b = a;
    b.pinned = true;
    EXPECT_NE(a, b);
    b = a;
    b.seed = 100;
    EXPECT_NE(a, b);
    b = a;
    b.origin = TokenOrigin::Manual;
    EXPECT_NE(a, b);
}

TEST(SamplingParams, EqualityComparesEveryField) {
    const SamplingParams p;
    EXPECT_EQ(p, (SamplingParams{0.7, 0.9, 1.0}));
    EXPECT_NE(p, (SamplingParams{0.5, 0.9, 1.0}));
    EXPECT_NE(p, (SamplingParams{0.7, 0.8, 1.0}));
    EXPECT_NE(p, (SamplingParams{0.7, 0.9, 2.0}));
}

// Saved projects store each window's seed and resample on from it: the rule must never change.
TEST(ResampledSeed, FollowsFromTheSeedAloneAndNeverChanges) {
    EXPECT_EQ(resampledSeed(7, Resample::Window), resampledSeed(7, Resample::Window));
    EXPECT_NE(resampledSeed(7, Resample::Window), resampledSeed(7, Resample::AllUnpinned));
    EXPECT_NE(resampledSeed(7, Resample::Window), resampledSeed(8, Resample::Window));
    // The values the rule gives today: a change would make saved projects resample differently.
    EXPECT_EQ(resampledSeed(7, Resample::Window), 970825312738601110ull);
    EXPECT_EQ(resampledSeed(7, Resample::AllUnpinned), 5344271698420614932ull);
}
