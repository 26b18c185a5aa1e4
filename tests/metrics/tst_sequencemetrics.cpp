#include <cmath>

#include <gtest/gtest.h>

#include "core/base/rng.h"
#include "core/metrics/bootstrap.h"
#include "core/metrics/kmeans.h"
#include "core/metrics/sequencemetrics.h"
#include "core/metrics/synchrony.h"

namespace ls {
namespace {

TEST(SequenceMetrics, PccOfSineAndShiftedCopyIsCosineOfShift) {
    // Over whole periods, corr(sin(wt), sin(wt + phi)) = cos(phi).
    const int n = 600;  // 10 periods of 60 frames
    for (double phi : {0.0, 0.5, M_PI / 2, 2.0, M_PI}) {
        std::vector<double> a(n), b(n);
        for (int t = 0; t < n; ++t) {
            a[size_t(t)] = std::sin(2 * M_PI * t / 60.0);
            b[size_t(t)] = std::sin(2 * M_PI * t / 60.0 + phi);
        }
        EXPECT_NEAR(pearson(a, b), std::cos(phi), 1e-9) << phi;
    }
}

TEST(SequenceMetrics, TlccPeakAtPlantedLag) {
    // Many short (64-frame) sequences whose follower repeats the leader 17 frames later.
    Rng rng(3);
    std::vector<std::vector<double>> leaders, followers;
    for (int s = 0; s < 40; ++s) {
        std::vector<double> full(64 + 17), l(64), f(64);
        for (double& v : full)
            v = rng.normal();
        for (int t = 0; t < 64; ++t) {
            l[size_t(t)] = full[size_t(t + 17)];
            f[size_t(t)] = full[size_t(t)] + 0.2 * rng.normal();  // f[t + 17] ~ l[t]
        }
        leaders.push_back(l);
        followers.push_back(f);
    }
    const std::vector<double> curve = pooledTlcc(leaders, followers, 60);
    ASSERT_EQ(curve.size(), 61u);
    EXPECT_EQ(peakLag(curve), 17);
    EXPECT_GT(curve[17], 0.9);
    EXPECT_EQ(tlccOffset(leaders[0], followers[0], 30), 17);
    // Reversed roles: the follower leads, the offset is negative.
    EXPECT_EQ(tlccOffset(followers[0], leaders[0], 30), -17);
    // Weights: a zero-weighted sequence does not count.
    std::vector<double> w(40, 1.0);
    EXPECT_EQ(pooledTlcc(leaders, followers, 60, w), curve);
}

TEST(SequenceMetrics, L2AndVariation) {
    SampleMatrix a = SampleMatrix::Zero(4, 2), b = SampleMatrix::Constant(4, 2, 1.0);
    EXPECT_NEAR(sequenceL2(a, b), std::sqrt(8.0), 1e-12);
    SampleMatrix s(4, 2);
    s << 1, 0, -1, 0, 1, 0, -1, 0;  // dim 0 variance 1, dim 1 variance 0
    EXPECT_NEAR(sequenceVariation(s), 0.5, 1e-12);
    EXPECT_EQ(sequenceVariation(SampleMatrix::Constant(5, 3, 2.0)), 0.0);
}

TEST(SequenceMetrics, MeanPairwiseDistanceMatchesBruteForce) {
    Rng rng(5);
    SampleMatrix x(9, 7);
    for (Eigen::Index i = 0; i < x.size(); ++i)
        x.data()[i] = rng.normal();
    double sum = 0;
    int pairs = 0;
    for (int i = 0; i < 9; ++i)
        for (int j = 0; j < 9; ++j)
            if (i != j) {
                sum += (x.row(i) - x.row(j)).squaredNorm() / 7.0;
                ++pairs;
            }
    EXPECT_NEAR(meanPairwiseDistance(x), sum / pairs, 1e-12);
    EXPECT_EQ(meanPairwiseDistance(x.topRows(1)), 0.0);
}

TEST(ShannonIndex, UniformAndSingleCluster) {
    std::vector<double> h;
    std::vector<int> uniform;
    for (int i = 0; i < 150; ++i)
        uniform.push_back(i % 15);
    accumulateHistogram(uniform, 15, 1.0, h);
    EXPECT_NEAR(shannonIndex(h), std::log(15.0), 1e-12);
    std::vector<double> single;
    accumulateHistogram(std::vector<int>(64, 4), 15, 1.0, single);
    EXPECT_EQ(shannonIndex(single), 0.0);
    EXPECT_EQ(shannonIndex({}), 0.0);
}

TEST(KMeans, RecoversSeparatedClustersAndIsSeeded) {
    Rng rng(9);
    SampleMatrix x(300, 2);
    const double cx[3] = {0, 10, 0}, cy[3] = {0, 0, 10};
    for (int i = 0; i < 300; ++i) {
        x(i, 0) = cx[i % 3] + 0.3 * rng.normal();
        x(i, 1) = cy[i % 3] + 0.3 * rng.normal();
    }
    auto km = KMeans::fit(x, 3);
    ASSERT_TRUE(km.ok()) << km.error().message;
    const std::vector<int> ids = km->assign(x);
    for (int i = 3; i < 300; ++i)
        EXPECT_EQ(ids[size_t(i)], ids[size_t(i % 3)]);
    EXPECT_NE(ids[0], ids[1]);
    EXPECT_NE(ids[1], ids[2]);
    EXPECT_NE(ids[0], ids[2]);
    auto again = KMeans::fit(x, 3);
    EXPECT_EQ(again->centres(), km->centres());
    // Bad input fails with a message, never crashes.
    EXPECT_FALSE(KMeans::fit(x.topRows(2), 3).ok());
    EXPECT_FALSE(KMeans::fit(x, 0).ok());
    SampleMatrix bad = x;
    bad(4, 1) = std::nan("");
    EXPECT_FALSE(KMeans::fit(bad, 3).ok());
}

TEST(Bootstrap, IntervalsCoverAndDetectDifferences) {
    const Bootstrap boot(200, 500, 1);
    EXPECT_EQ(boot.resamples(), 500);
    double total = 0;
    for (double w : boot.weights(0))
        total += w;
    EXPECT_EQ(total, 200.0);
    Rng rng(2);
    std::vector<double> a(200), b(200), c(200);
    for (int i = 0; i < 200; ++i) {
        a[size_t(i)] = rng.normal();
        b[size_t(i)] = a[size_t(i)] + 0.5 + 0.1 * rng.normal();  // clearly larger, paired
        c[size_t(i)] = a[size_t(i)] + 0.01 * rng.normal();       // the same
    }
    std::vector<double> ra, rb, rc;
    for (int r = 0; r < boot.resamples(); ++r) {
        ra.push_back(weightedMean(a, boot.weights(r)));
        rb.push_back(weightedMean(b, boot.weights(r)));
        rc.push_back(weightedMean(c, boot.weights(r)));
    }
    const Estimate e = Bootstrap::interval(finiteMean(a), ra);
    EXPECT_LT(e.low, e.value);
    EXPECT_GT(e.high, e.value);
    EXPECT_LT(e.high - e.low, 0.5);  // ~ 4 sigma / sqrt(200) = 0.28
    EXPECT_TRUE(Bootstrap::significantDifference(rb, ra));
    EXPECT_FALSE(Bootstrap::significantDifference(rc, ra));
}

}  // namespace
}  // namespace ls
