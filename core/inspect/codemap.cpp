#include "core/inspect/codemap.h"

#include <algorithm>
#include <numeric>

#include <Eigen/Eigenvalues>

namespace ls {

CodeMap computeCodeMap(const Eigen::MatrixXf& vectors, int neighbourCount) {
    CodeMap map;
    const Eigen::Index k = vectors.rows(), d = vectors.cols();
    map.coordinates = Eigen::MatrixX2f::Zero(k, 2);
    map.neighbours.assign(size_t(k), {});
    map.neighbourDistance.assign(size_t(k), {});
    if (k == 0 || d == 0)
        return map;
    const Eigen::MatrixXd x = vectors.cast<double>();
    const Eigen::MatrixXd centred = x.rowwise() - x.colwise().mean();
    const Eigen::MatrixXd cov =
        centred.transpose() * centred / double(std::max<Eigen::Index>(k - 1, 1));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(cov);
    const Eigen::VectorXd values = solver.eigenvalues();  // ascending
    const double total = std::max(values.sum(), 1e-30);
    for (int axis = 0; axis < 2 && axis < d; ++axis) {
        const Eigen::Index col = d - 1 - axis;
        Eigen::VectorXd v = solver.eigenvectors().col(col);
        Eigen::Index biggest = 0;
        v.cwiseAbs().maxCoeff(&biggest);
        if (v(biggest) < 0)
            v = -v;
        map.coordinates.col(axis) = (centred * v).cast<float>();
        map.explained[axis] = std::max(values(col), 0.0) / total;
    }
    const int n = std::clamp(neighbourCount, 0, int(k) - 1);
    std::vector<int> order(static_cast<size_t>(k));
    std::vector<double> dist(static_cast<size_t>(k));
    for (Eigen::Index a = 0; a < k; ++a) {
        for (Eigen::Index b = 0; b < k; ++b)
            dist[size_t(b)] = (x.row(a) - x.row(b)).squaredNorm();
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(),
                         [&](int i, int j) { return dist[size_t(i)] < dist[size_t(j)]; });
        for (int c : order) {
            if (c == a)
                continue;
            if (int(map.neighbours[size_t(a)].size()) >= n)
                break;
            map.neighbours[size_t(a)].push_back(c);
            map.neighbourDistance[size_t(a)].push_back(float(std::sqrt(dist[size_t(c)])));
        }
    }
    return map;
}

}  // namespace ls
