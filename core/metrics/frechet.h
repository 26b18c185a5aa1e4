#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/metrics/crossproduct.h"

namespace ls {

// Frechet distance between the Gaussians fitted to two sample sets (FD, as in FID / the paper's
// realism metric): |mu1 - mu2|^2 + tr(S1) + tr(S2) - 2 tr((S1 S2)^{1/2}), with unbiased
// covariances (divisor n - 1, as numpy's cov). Rows are samples (one whole sequence flattened to
// T*d values), columns dimensions. Covariances may be rank-deficient (n < d, the usual case for
// 64-frame sequences): every matrix square root is taken through a symmetric eigendecomposition
// with negative round-off eigenvalues clamped to zero, so the result stays finite (and a
// negative round-off total is returned as 0).
//
// Fast path (n < d): with A = (X1 - mu1)/sqrt(n1-1) and B = (X2 - mu2)/sqrt(n2-1), S1 = A^T A and
// S2 = B^T B, and the non-zero eigenvalues of S1 S2 are those of (A B^T)(A B^T)^T, so
// tr((S1 S2)^{1/2}) is the sum of the singular values of the n1 x n2 matrix A B^T. Cost
// O(n1 n2 d + n^3) instead of O(d^3). When d is small the d x d formulation is used instead.
// Returns NaN when either set has fewer than 2 rows; column counts must match (assert).
double frechetDistance(const SampleMatrix& x1, const SampleMatrix& x2);

// The d x d float64 reference: covariances, S1^{1/2} by eigendecomposition, then the eigenvalues
// of S1^{1/2} S2 S1^{1/2}. O(d^3); for tests and the benchmark.
double frechetDistanceDense(const SampleMatrix& x1, const SampleMatrix& x2);

// FD of two Gaussians given by mean and covariance (symmetric positive semi-definite, d x d).
double frechetDistanceGaussian(const Eigen::VectorXd& mu1, const Eigen::MatrixXd& s1,
                               const Eigen::VectorXd& mu2, const Eigen::MatrixXd& s2);

// tr((S1 S2)^{1/2}) for symmetric PSD S1, S2 (the cross term of the FD), via
// tr((S1^{1/2} S2 S1^{1/2})^{1/2}).
double traceSqrtProduct(const Eigen::MatrixXd& s1, const Eigen::MatrixXd& s2);

// FD between two sample sets under many re-weightings of their rows (bootstrap resamples):
// the Gram matrices X1 X1^T, X2 X2^T, X1 X2^T are computed once; each distance() then costs
// O(n^3) in the number of distinct resampled rows, independent of d.
class FrechetResampler final {
public:
    FrechetResampler(const SampleMatrix& x1, const SampleMatrix& x2);

    // FD with integer (or real, non-negative) multiplicities per row: w1 has x1.rows() entries,
    // w2 x2.rows(). A resample with w = counts gives the FD of the resampled sets exactly. NaN
    // if either total weight is below 2 or the sizes do not match.
    double distance(const std::vector<double>& w1, const std::vector<double>& w2) const;
    // The unweighted FD (all weights 1).
    double distance() const;

private:
    Eigen::MatrixXd m_g11, m_g22, m_g12;
};

}  // namespace ls
