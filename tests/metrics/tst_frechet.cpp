#include <cmath>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "core/base/rng.h"
#include "core/metrics/crossproduct.h"
#include "core/metrics/frechet.h"

namespace ls {
namespace {

SampleMatrix randomSamples(int n, int d, uint64_t seed, double scale = 1.0, double offset = 0.0) {
    Rng rng(seed);
    SampleMatrix x(n, d);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < d; ++j)
            x(i, j) = offset + scale * rng.normal();
    return x;
}

Eigen::MatrixXd randomSpd(int d, uint64_t seed) {
    const SampleMatrix a = randomSamples(d, d, seed);
    return a.transpose() * a / double(d) + 0.1 * Eigen::MatrixXd::Identity(d, d);
}

TEST(CrossProduct, MatchesEigenProductForOddShapes) {
    for (auto [n1, n2, d] :
         {std::tuple{37, 53, 101}, std::tuple{64, 64, 640}, std::tuple{5, 130, 77}}) {
        const SampleMatrix a = randomSamples(n1, d, 1), b = randomSamples(n2, d, 2);
        const Eigen::MatrixXd ref = a * b.transpose();
        const Eigen::MatrixXd c = crossProduct(a, b);
        ASSERT_EQ(c.rows(), n1);
        ASSERT_EQ(c.cols(), n2);
        EXPECT_LT((c - ref).cwiseAbs().maxCoeff(), 1e-10 * ref.cwiseAbs().maxCoeff())
            << crossProductKernel();
    }
}

TEST(CrossProduct, CentredAndGramVariantsMatchEigen) {
    const SampleMatrix a = randomSamples(70, 333, 3, 1.0, 4.0), b = randomSamples(41, 333, 4);
    const Eigen::RowVectorXd ma = a.colwise().mean(), mb = b.colwise().mean();
    const SampleMatrix ca = a.rowwise() - ma, cb = b.rowwise() - mb;
    const Eigen::MatrixXd ref = ca * cb.transpose();
    EXPECT_LT((centredCrossProduct(a, ma, b, mb) - ref).cwiseAbs().maxCoeff(),
              1e-10 * ref.cwiseAbs().maxCoeff());
    const Eigen::MatrixXd g = a * a.transpose();
    EXPECT_LT((gramProduct(a) - g).cwiseAbs().maxCoeff(), 1e-10 * g.cwiseAbs().maxCoeff());
}

TEST(Frechet, GaussianClosedFormDiagonal) {
    // Diagonal covariances commute: FD = |mu1 - mu2|^2 + sum (sqrt(a_i) - sqrt(b_i))^2.
    Eigen::VectorXd mu1(3), mu2(3), a(3), b(3);
    mu1 << 1, 2, 3;
    mu2 << 0, 2, 5;
    a << 4, 1, 9;
    b << 1, 1, 16;
    const double expected = 1 + 0 + 4 + (2 - 1) * (2 - 1) + 0 + (3 - 4) * (3 - 4);
    EXPECT_NEAR(frechetDistanceGaussian(mu1, a.asDiagonal(), mu2, b.asDiagonal()), expected, 1e-12);
}

TEST(Frechet, GaussianClosedFormScaledCovariance) {
    // S2 = c^2 S1: tr((S1 S2)^{1/2}) = c tr S1, so FD = |dmu|^2 + (1 - c)^2 tr S1.
    const Eigen::MatrixXd s1 = randomSpd(12, 3);
    Eigen::VectorXd mu1 = Eigen::VectorXd::Zero(12), mu2 = Eigen::VectorXd::Constant(12, 0.5);
    const double c = 3.0;
    const double expected = 12 * 0.25 + (1 - c) * (1 - c) * s1.trace();
    EXPECT_NEAR(frechetDistanceGaussian(mu1, s1, mu2, c * c * s1), expected, 1e-9 * expected);
}

TEST(Frechet, GaussianOfNonCommutingCovariancesMatchesDefinition) {
    // tr sqrt(S1 S2) via the eigenvalues of S1 S2 (real, non-negative: similar to a PSD matrix).
    const Eigen::MatrixXd s1 = randomSpd(8, 4), s2 = randomSpd(8, 5);
    Eigen::EigenSolver<Eigen::MatrixXd> es(s1 * s2);
    double expected = 0;
    for (int i = 0; i < 8; ++i)
        expected += std::sqrt(es.eigenvalues()(i).real());
    EXPECT_NEAR(traceSqrtProduct(s1, s2), expected, 1e-9 * expected);
}

TEST(Frechet, SetWithItselfIsZero) {
    // Rank-deficient (n < d): the covariance has rank n - 1.
    const SampleMatrix x = randomSamples(30, 200, 7, 2.0, 5.0);
    const double trace = 200 * 4.0;
    EXPECT_NEAR(frechetDistance(x, x), 0.0, 1e-9 * trace);
    EXPECT_NEAR(frechetDistanceDense(x, x), 0.0, 1e-7 * trace);
    EXPECT_NEAR(FrechetResampler(x, x).distance(), 0.0, 1e-9 * trace);
    // Full rank too (d < n: the d x d path).
    const SampleMatrix y = randomSamples(300, 6, 8);
    EXPECT_NEAR(frechetDistance(y, y), 0.0, 1e-9);
}

TEST(Frechet, FastMatchesDenseReferenceOnRandomData) {
    // Low-rank path (n < d), different sizes and distributions.
    const SampleMatrix x1 = randomSamples(60, 300, 11, 1.0, 0.0);
    const SampleMatrix x2 = randomSamples(45, 300, 12, 1.5, 0.3);
    // The dense reference itself carries ~sqrt(eps) noise per null-space eigenvalue of the
    // rank-deficient covariances (sqrt of round-off), so agreement is ~1e-8, well inside the
    // 1e-6 the benchmark requires.
    const double dense = frechetDistanceDense(x1, x2);
    EXPECT_LT(std::fabs(frechetDistance(x1, x2) - dense), 1e-7 * dense);
    EXPECT_LT(std::fabs(FrechetResampler(x1, x2).distance() - dense), 1e-7 * dense);
    // Correlated data with a large common offset (cancellation-prone).
    SampleMatrix y1 = randomSamples(80, 120, 13), y2 = randomSamples(80, 120, 14);
    y2 = 0.8 * y1 + 0.6 * y2;
    y1.array() += 100.0;
    y2.array() += 100.2;
    const double d2 = frechetDistanceDense(y1, y2);
    EXPECT_LT(std::fabs(frechetDistance(y1, y2) - d2), 1e-6 * d2);
    EXPECT_LT(std::fabs(FrechetResampler(y1, y2).distance() - d2), 1e-6 * d2);
}

TEST(Frechet, SampleEstimateApproachesGaussianValue) {
    // Many samples from N(0, I) and N(1, 4 I) in 3 dims: FD -> 3 + 3 (2 - 1)^2 = 6.
    const SampleMatrix a = randomSamples(20000, 3, 21, 1.0, 0.0);
    const SampleMatrix b = randomSamples(20000, 3, 22, 2.0, 1.0);
    EXPECT_NEAR(frechetDistance(a, b), 6.0, 0.15);
}

TEST(Frechet, RankDeficientStaysFinite) {
    const SampleMatrix a = randomSamples(3, 300, 31), b = randomSamples(4, 300, 32);
    EXPECT_TRUE(std::isfinite(frechetDistance(a, b)));
    EXPECT_TRUE(std::isfinite(frechetDistanceDense(a, b)));
    // Constant sets: zero covariance, FD = |dmu|^2.
    SampleMatrix c = SampleMatrix::Constant(5, 10, 1.0), d = SampleMatrix::Constant(5, 10, 3.0);
    EXPECT_NEAR(frechetDistance(c, d), 40.0, 1e-9);
    EXPECT_NEAR(frechetDistanceDense(c, d), 40.0, 1e-9);
    EXPECT_TRUE(std::isnan(frechetDistance(c.topRows(1), d)));
}

TEST(Frechet, ResamplerWeightsEqualDuplicatedRows) {
    const SampleMatrix x1 = randomSamples(20, 50, 41), x2 = randomSamples(20, 50, 42, 1.2);
    std::vector<double> w(20, 0.0);
    w[0] = 3;
    w[3] = 1;
    w[7] = 2;
    w[19] = 4;
    std::vector<int> rows;
    for (int i = 0; i < 20; ++i)
        for (int k = 0; k < int(w[size_t(i)]); ++k)
            rows.push_back(i);
    SampleMatrix d1(rows.size(), 50), d2(rows.size(), 50);
    for (size_t r = 0; r < rows.size(); ++r) {
        d1.row(Eigen::Index(r)) = x1.row(rows[r]);
        d2.row(Eigen::Index(r)) = x2.row(rows[r]);
    }
    const double expected = frechetDistanceDense(d1, d2);
    EXPECT_NEAR(FrechetResampler(x1, x2).distance(w, w), expected, 1e-7 * expected);
    EXPECT_TRUE(std::isnan(FrechetResampler(x1, x2).distance({1.0}, w)));
}

}  // namespace
}  // namespace ls
