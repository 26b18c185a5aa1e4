#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/model/generator.h"

namespace ls {

// The predictor's full distribution for every window of the current clip (docs/inspector.md):
// windows x K, row k = Generator::distribution(k) (after temperature, before top-p). A row is
// zero for NoVQ models.
Eigen::MatrixXf clipDistributionMatrix(Generator& generator);

// The `count` codes of largest summed probability over the matrix's rows, largest first.
std::vector<int> topCodes(const Eigen::MatrixXf& matrix, int count);

}  // namespace ls
