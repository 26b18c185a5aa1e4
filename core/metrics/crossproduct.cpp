#include "core/metrics/crossproduct.h"

#include <immintrin.h>

#include <algorithm>
#include <cassert>
#include <vector>

namespace ls {

namespace {

// AVX-512 kernel in the classic packed-GEMM shape: C (n1 x n2) += A_panel * B_panel^T with
// 8-row panels of A and 16-row panels of B packed depth-major, so the micro-kernel broadcasts
// one value of A and multiplies it with 16 contiguous values of B (two registers), keeping an
// 8 x 16 tile of C in 16 registers over a depth block. No horizontal sums.
constexpr int kMr = 8;    // rows of A per micro-tile
constexpr int kNr = 16;   // rows of B per micro-tile (two 8-double registers)
constexpr int kKc = 256;  // depth per block

// Packs rows [r0, r0 + width) of m (zero beyond its end) depth-major: out[k * width + r].
void packPanel(const SampleMatrix& m, const double* mean, Eigen::Index r0, int width,
               Eigen::Index k0, int kc, double* out) {
    for (int r = 0; r < width; ++r) {
        const Eigen::Index row = r0 + r;
        if (row < m.rows()) {
            const double* src = m.data() + row * m.cols() + k0;
            if (mean)
                for (int k = 0; k < kc; ++k)
                    out[size_t(k) * size_t(width) + size_t(r)] = src[k] - mean[k0 + k];
            else
                for (int k = 0; k < kc; ++k)
                    out[size_t(k) * size_t(width) + size_t(r)] = src[k];
        } else {
            for (int k = 0; k < kc; ++k)
                out[size_t(k) * size_t(width) + size_t(r)] = 0.0;
        }
    }
}

__attribute__((target("avx512f"))) void microAvx512(const double* ap, const double* bp, int kc,
                                                    double* c, Eigen::Index ldc) {
    __m512d acc[kMr][2];
    for (int r = 0; r < kMr; ++r) {
        acc[r][0] = _mm512_loadu_pd(c + r * ldc);
        acc[r][1] = _mm512_loadu_pd(c + r * ldc + 8);
    }
    for (int k = 0; k < kc; ++k) {
        const __m512d b0 = _mm512_loadu_pd(bp + size_t(k) * kNr);
        const __m512d b1 = _mm512_loadu_pd(bp + size_t(k) * kNr + 8);
        const double* a = ap + size_t(k) * kMr;
        for (int r = 0; r < kMr; ++r) {
            const __m512d av = _mm512_set1_pd(a[r]);
            acc[r][0] = _mm512_fmadd_pd(av, b0, acc[r][0]);
            acc[r][1] = _mm512_fmadd_pd(av, b1, acc[r][1]);
        }
    }
    for (int r = 0; r < kMr; ++r) {
        _mm512_storeu_pd(c + r * ldc, acc[r][0]);
        _mm512_storeu_pd(c + r * ldc + 8, acc[r][1]);
    }
}

// c: (n1 rounded up to kMr) x (n2 rounded up to kNr), row-major, zero-initialised.
// With `symmetric` (a == b, same mean) only the tiles on or above the diagonal are computed.
void productAvx512(const SampleMatrix& a, const double* ma, const SampleMatrix& b, const double* mb,
                   bool symmetric, double* c, Eigen::Index ldc) {
    const Eigen::Index n1 = a.rows(), n2 = b.rows(), depth = a.cols();
    const Eigen::Index p1 = (n1 + kMr - 1) / kMr, p2 = (n2 + kNr - 1) / kNr;
    std::vector<double> ap(size_t(p1) * kMr * kKc), bp(size_t(p2) * kNr * kKc);
    for (Eigen::Index k0 = 0; k0 < depth; k0 += kKc) {
        const int kc = int(std::min<Eigen::Index>(kKc, depth - k0));
        for (Eigen::Index i = 0; i < p1; ++i)
            packPanel(a, ma, i * kMr, kMr, k0, kc, ap.data() + size_t(i) * kMr * kKc);
        for (Eigen::Index j = 0; j < p2; ++j)
            packPanel(b, mb, j * kNr, kNr, k0, kc, bp.data() + size_t(j) * kNr * kKc);
        for (Eigen::Index j = 0; j < p2; ++j)
            for (Eigen::Index i = 0; i < p1 && (!symmetric || i * kMr < (j + 1) * kNr); ++i)
                microAvx512(ap.data() + size_t(i) * kMr * kKc, bp.data() + size_t(j) * kNr * kKc,
                            kc, c + i * kMr * ldc + j * kNr, ldc);
    }
}

enum class Kernel { Avx512, Eigen };

Kernel detectKernel() {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") ? Kernel::Avx512 : Kernel::Eigen;
}

Kernel kernel() {
    static const Kernel k = detectKernel();
    return k;
}

}  // namespace

const char* crossProductKernel() {
    return kernel() == Kernel::Avx512 ? "avx512" : "eigen";
}

namespace {

Eigen::MatrixXd product(const SampleMatrix& a, const Eigen::RowVectorXd* ma, const SampleMatrix& b,
                        const Eigen::RowVectorXd* mb, bool symmetric) {
    assert(a.cols() == b.cols());
    if (kernel() == Kernel::Eigen || a.rows() * b.rows() * a.cols() < 32 * 32 * 32) {
        if (!ma && !mb)
            return a * b.transpose();
        const SampleMatrix ca = ma ? SampleMatrix(a.rowwise() - *ma) : a;
        const SampleMatrix cb = mb ? SampleMatrix(b.rowwise() - *mb) : b;
        return ca * cb.transpose();
    }
    const Eigen::Index rows = (a.rows() + kMr - 1) / kMr * kMr;
    const Eigen::Index cols = (b.rows() + kNr - 1) / kNr * kNr;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c =
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>::Zero(rows, cols);
    productAvx512(a, ma ? ma->data() : nullptr, b, mb ? mb->data() : nullptr, symmetric, c.data(),
                  cols);
    Eigen::MatrixXd out = c.topLeftCorner(a.rows(), b.rows());
    if (symmetric)  // the upper triangle is complete: mirror it
        out.triangularView<Eigen::StrictlyLower>() = out.transpose();
    return out;
}

}  // namespace

Eigen::MatrixXd centredCrossProduct(const SampleMatrix& a, const Eigen::RowVectorXd& meanA,
                                    const SampleMatrix& b, const Eigen::RowVectorXd& meanB) {
    return product(a, &meanA, b, &meanB, false);
}

Eigen::MatrixXd gramProduct(const SampleMatrix& m) {
    return product(m, nullptr, m, nullptr, true);
}

Eigen::MatrixXd crossProduct(const SampleMatrix& a, const SampleMatrix& b) {
    return product(a, nullptr, b, nullptr, false);
}

}  // namespace ls
