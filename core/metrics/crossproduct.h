#pragma once

#include <Eigen/Core>

namespace ls {

// Row-major double matrix: one sample (a flattened sequence) per row.
using SampleMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// a * b^T for a (n1 x d) and b (n2 x d): the n1 x n2 matrix of row dot products, in float64.
// Uses a packed AVX-512 kernel when the CPU has one (checked at run time), Eigen's product
// otherwise; single-threaded. Column counts that differ are a broken invariant (assert).
Eigen::MatrixXd crossProduct(const SampleMatrix& a, const SampleMatrix& b);

// (a - 1 meanA) * (b - 1 meanB)^T: the cross product of the rows centred on the given means
// (row vectors of a.cols() values), centring while packing instead of copying the inputs.
Eigen::MatrixXd centredCrossProduct(const SampleMatrix& a, const Eigen::RowVectorXd& meanA,
                                    const SampleMatrix& b, const Eigen::RowVectorXd& meanB);

// m * m^T (symmetric; about half the work of crossProduct(m, m)).
Eigen::MatrixXd gramProduct(const SampleMatrix& m);

// Which kernel crossProduct uses on this CPU: "avx512" or "eigen".
const char* crossProductKernel();

}  // namespace ls
