#include "core/inspect/clipdistribution.h"

#include <algorithm>
#include <numeric>

namespace ls {

Eigen::MatrixXf clipDistributionMatrix(Generator& generator) {
    const int windows = generator.windowCount();
    const int k = generator.bundle().config().vq.codebookSize;
    Eigen::MatrixXf m = Eigen::MatrixXf::Zero(windows, k);
    for (int w = 0; w < windows; ++w) {
        const std::vector<float> p = generator.distribution(w);
        if (int(p.size()) == k)
            m.row(w) = Eigen::Map<const Eigen::RowVectorXf>(p.data(), k);
    }
    return m;
}

std::vector<int> topCodes(const Eigen::MatrixXf& matrix, int count) {
    const Eigen::RowVectorXf sum = matrix.colwise().sum();
    std::vector<int> order(static_cast<size_t>(sum.size()));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return sum(a) > sum(b); });
    order.resize(size_t(std::clamp(count, 0, int(order.size()))));
    return order;
}

}  // namespace ls
