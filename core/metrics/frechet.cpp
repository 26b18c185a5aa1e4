#include "core/metrics/frechet.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include <vector>

#include <Eigen/Eigenvalues>

#ifdef LS_HAVE_LAPACK
extern "C" void dsyevd_(const char* jobz, const char* uplo, const int* n, double* a, const int* lda,
                        double* w, double* work, const int* lwork, int* iwork, const int* liwork,
                        int* info);
#endif

namespace ls {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Eigenvalues of a symmetric matrix. LAPACK's divide-and-conquer dsyevd (blocked, on OpenBLAS)
// takes 0.06 s for 1024 x 1024 where Eigen's solver takes 0.10-0.15 s; Eigen is the fallback.
Eigen::VectorXd symmetricEigenvalues(Eigen::MatrixXd s) {
#ifdef LS_HAVE_LAPACK
    const int n = int(s.rows());
    Eigen::VectorXd w(n);
    int lwork = -1, liwork = -1, info = 0, iworkQuery = 0;
    double workQuery = 0;
    dsyevd_("N", "L", &n, s.data(), &n, w.data(), &workQuery, &lwork, &iworkQuery, &liwork, &info);
    if (info == 0) {
        lwork = int(workQuery);
        liwork = std::max(1, iworkQuery);
        std::vector<double> work(static_cast<size_t>(std::max(1, lwork)));
        std::vector<int> iwork(static_cast<size_t>(liwork));
        dsyevd_("N", "L", &n, s.data(), &n, w.data(), work.data(), &lwork, iwork.data(), &liwork,
                &info);
        if (info == 0)
            return w;
    }
    // Not converged (info > 0): fall through to Eigen's QR iteration.
#endif
    return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s, Eigen::EigenvaluesOnly).eigenvalues();
}

double sumSqrtEigenvalues(const Eigen::MatrixXd& symmetric) {
    if (symmetric.rows() == 0)
        return 0.0;
    const Eigen::VectorXd values = symmetricEigenvalues(0.5 * (symmetric + symmetric.transpose()));
    double sum = 0.0;
    for (Eigen::Index i = 0; i < values.size(); ++i)
        sum += std::sqrt(std::max(values(i), 0.0));
    return sum;
}

Eigen::MatrixXd symmetricSqrt(const Eigen::MatrixXd& m) {
    const Eigen::MatrixXd s = 0.5 * (m + m.transpose());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(s);
    const Eigen::VectorXd root = solver.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    return solver.eigenvectors() * root.asDiagonal() * solver.eigenvectors().transpose();
}

// Rows minus their mean, scaled by 1/sqrt(n - 1): A with S = A^T A.
SampleMatrix centredScaled(const SampleMatrix& x, Eigen::RowVectorXd& mean) {
    mean = x.colwise().mean();
    SampleMatrix a = x.rowwise() - mean;
    a /= std::sqrt(double(x.rows() - 1));
    return a;
}

// Sum of singular values of M (n1 x n2): sqrt of the eigenvalues of the smaller Gram matrix.
double nuclearNorm(const Eigen::MatrixXd& m) {
    if (m.rows() <= m.cols()) {
        const SampleMatrix r = m;
        return sumSqrtEigenvalues(gramProduct(r));
    }
    const SampleMatrix r = m.transpose();
    return sumSqrtEigenvalues(gramProduct(r));
}

double fromCovariances(const SampleMatrix& a, const SampleMatrix& b, double meanTerm) {
    const Eigen::MatrixXd s1 = a.transpose() * a, s2 = b.transpose() * b;
    return std::max(0.0, meanTerm + s1.trace() + s2.trace() - 2.0 * traceSqrtProduct(s1, s2));
}

}  // namespace

double traceSqrtProduct(const Eigen::MatrixXd& s1, const Eigen::MatrixXd& s2) {
    const Eigen::MatrixXd r = symmetricSqrt(s1);
    return sumSqrtEigenvalues(r * s2 * r);
}

double frechetDistanceGaussian(const Eigen::VectorXd& mu1, const Eigen::MatrixXd& s1,
                               const Eigen::VectorXd& mu2, const Eigen::MatrixXd& s2) {
    return (mu1 - mu2).squaredNorm() + s1.trace() + s2.trace() - 2.0 * traceSqrtProduct(s1, s2);
}

double frechetDistance(const SampleMatrix& x1, const SampleMatrix& x2) {
    assert(x1.cols() == x2.cols());
    if (x1.rows() < 2 || x2.rows() < 2)
        return kNaN;
    const double n1 = double(x1.rows()), n2 = double(x2.rows()), d = double(x1.cols());
    const double nMin = std::min(n1, n2), nMax = std::max(n1, n2);
    // Rough flop counts of the two formulations (products, then eigensolvers: ~10 d^3 for a
    // decomposition with vectors, ~2 n^3 without).
    const double lowRankCost = n1 * n2 * d + 0.5 * nMin * nMin * nMax + 2.0 * nMin * nMin * nMin;
    const double denseCost = (n1 + n2) * d * d + 14.0 * d * d * d;
    if (denseCost < lowRankCost) {
        Eigen::RowVectorXd mu1, mu2;
        const SampleMatrix a = centredScaled(x1, mu1), b = centredScaled(x2, mu2);
        return fromCovariances(a, b, (mu1 - mu2).squaredNorm());
    }
    // Centred while packing: no n x d copies.
    const Eigen::RowVectorXd mu1 = x1.colwise().mean(), mu2 = x2.colwise().mean();
    const double tr1 = (x1.rowwise() - mu1).squaredNorm() / (n1 - 1);
    const double tr2 = (x2.rowwise() - mu2).squaredNorm() / (n2 - 1);
    const Eigen::MatrixXd m =
        centredCrossProduct(x1, mu1, x2, mu2) / std::sqrt((n1 - 1) * (n2 - 1));
    return std::max(0.0, (mu1 - mu2).squaredNorm() + tr1 + tr2 - 2.0 * nuclearNorm(m));
}

double frechetDistanceDense(const SampleMatrix& x1, const SampleMatrix& x2) {
    assert(x1.cols() == x2.cols());
    if (x1.rows() < 2 || x2.rows() < 2)
        return kNaN;
    Eigen::RowVectorXd mu1, mu2;
    const SampleMatrix a = centredScaled(x1, mu1), b = centredScaled(x2, mu2);
    return fromCovariances(a, b, (mu1 - mu2).squaredNorm());
}

FrechetResampler::FrechetResampler(const SampleMatrix& x1, const SampleMatrix& x2) {
    assert(x1.cols() == x2.cols());
    // FD is invariant to a common shift: centring both on their joint mean keeps the Gram
    // matrices free of the cancellation a large common offset would cause.
    Eigen::RowVectorXd centre = Eigen::RowVectorXd::Zero(x1.cols());
    if (x1.rows() + x2.rows() > 0)
        centre = (x1.colwise().sum() + x2.colwise().sum()) / double(x1.rows() + x2.rows());
    const SampleMatrix c1 = x1.rowwise() - centre, c2 = x2.rowwise() - centre;
    m_g11 = crossProduct(c1, c1);
    m_g22 = crossProduct(c2, c2);
    m_g12 = crossProduct(c1, c2);
}

double FrechetResampler::distance() const {
    return distance(std::vector<double>(size_t(m_g11.rows()), 1.0),
                    std::vector<double>(size_t(m_g22.rows()), 1.0));
}

double FrechetResampler::distance(const std::vector<double>& w1,
                                  const std::vector<double>& w2) const {
    if (Eigen::Index(w1.size()) != m_g11.rows() || Eigen::Index(w2.size()) != m_g22.rows())
        return kNaN;
    std::vector<int> i1, i2;
    for (size_t i = 0; i < w1.size(); ++i)
        if (w1[i] > 0)
            i1.push_back(int(i));
    for (size_t i = 0; i < w2.size(); ++i)
        if (w2[i] > 0)
            i2.push_back(int(i));
    const int m1 = int(i1.size()), m2 = int(i2.size());
    Eigen::VectorXd v1(m1), v2(m2);
    for (int i = 0; i < m1; ++i)
        v1(i) = w1[size_t(i1[size_t(i)])];
    for (int i = 0; i < m2; ++i)
        v2(i) = w2[size_t(i2[size_t(i)])];
    const double n1 = v1.sum(), n2 = v2.sum();
    if (n1 < 2 || n2 < 2)
        return kNaN;
    Eigen::MatrixXd g11(m1, m1), g22(m2, m2), g12(m1, m2);
    for (int i = 0; i < m1; ++i)
        for (int j = 0; j < m1; ++j)
            g11(i, j) = m_g11(i1[size_t(i)], i1[size_t(j)]);
    for (int i = 0; i < m2; ++i)
        for (int j = 0; j < m2; ++j)
            g22(i, j) = m_g22(i2[size_t(i)], i2[size_t(j)]);
    for (int i = 0; i < m1; ++i)
        for (int j = 0; j < m2; ++j)
            g12(i, j) = m_g12(i1[size_t(i)], i2[size_t(j)]);
    // With mu = X^T w / n: X mu = G w / n, and |mu|^2 = w^T G w / n^2.
    const Eigen::VectorXd p11 = g11 * v1 / n1;              // x_i . mu1, i in set 1
    const Eigen::VectorXd p22 = g22 * v2 / n2;              // x_j . mu2, j in set 2
    const Eigen::VectorXd p12 = g12 * v2 / n2;              // x_i . mu2, i in set 1
    const Eigen::VectorXd p21 = g12.transpose() * v1 / n1;  // mu1 . x_j, j in set 2
    const double mu11 = v1.dot(p11) / n1, mu22 = v2.dot(p22) / n2, mu12 = v1.dot(p12) / n1;
    const double meanTerm = mu11 + mu22 - 2.0 * mu12;
    // tr S = sum_i w_i |x_i - mu|^2 / (n - 1).
    double tr1 = 0, tr2 = 0;
    for (int i = 0; i < m1; ++i)
        tr1 += v1(i) * (g11(i, i) - 2.0 * p11(i) + mu11);
    for (int j = 0; j < m2; ++j)
        tr2 += v2(j) * (g22(j, j) - 2.0 * p22(j) + mu22);
    tr1 /= n1 - 1;
    tr2 /= n2 - 1;
    // M_ij = sqrt(w1_i / (n1-1)) (x_i - mu1) . (x_j - mu2) sqrt(w2_j / (n2-1)).
    Eigen::MatrixXd m(m1, m2);
    for (int i = 0; i < m1; ++i)
        for (int j = 0; j < m2; ++j)
            m(i, j) = (g12(i, j) - p12(i) - p21(j) + mu12) * std::sqrt(v1(i) / (n1 - 1)) *
                      std::sqrt(v2(j) / (n2 - 1));
    return std::max(0.0, meanTerm + tr1 + tr2 - 2.0 * nuclearNorm(m));
}

}  // namespace ls
