#include "core/track/temporalfilter.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace ls {

namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

std::vector<double> smoothWithoutLag(const std::vector<double>& x,
                                     const SmoothingSettings& settings) {
    const int n = int(x.size());
    const int order = std::clamp(settings.order, 0, 3);
    const int h = std::max(0, settings.halfWindow);
    if (n < order + 2 || h == 0)
        return x;
    std::vector<double> y(static_cast<size_t>(n));
    for (int t = 0; t < n; ++t) {
        const int a = std::max(0, t - h), b = std::min(n - 1, t + h);
        const int m = b - a + 1;
        const int terms = std::min(order + 1, m);
        // Least-squares polynomial in the offset from t; its value at t is the constant term.
        Eigen::MatrixXd v(m, terms);
        Eigen::VectorXd rhs(m);
        for (int i = 0; i < m; ++i) {
            const double u = double(a + i - t) / double(h);
            double p = 1.0;
            for (int k = 0; k < terms; ++k, p *= u)
                v(i, k) = p;
            rhs(i) = x[size_t(a + i)];
        }
        const Eigen::VectorXd c = (v.transpose() * v).ldlt().solve(v.transpose() * rhs);
        y[size_t(t)] = c(0);
    }
    return y;
}

void fillGaps(std::vector<double>& x, const std::vector<bool>& valid) {
    const long n = long(x.size());
    long first = -1, last = -1;
    for (long i = 0; i < n; ++i)
        if (valid[size_t(i)]) {
            if (first < 0)
                first = i;
            last = i;
        }
    if (first < 0)
        return;
    for (long i = 0; i < first; ++i)
        x[size_t(i)] = x[size_t(first)];
    for (long i = last + 1; i < n; ++i)
        x[size_t(i)] = x[size_t(last)];
    long a = first;
    for (long i = first + 1; i <= last; ++i) {
        if (!valid[size_t(i)])
            continue;
        if (i > a + 1)
            for (long j = a + 1; j < i; ++j) {
                const double u = double(j - a) / double(i - a);
                const double w = 0.5 - 0.5 * std::cos(kPi * u);
                x[size_t(j)] = (1.0 - w) * x[size_t(a)] + w * x[size_t(i)];
            }
        a = i;
    }
}

}  // namespace ls
