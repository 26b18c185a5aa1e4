#include "core/metrics/sequencemetrics.h"

#include <cassert>
#include <cmath>

#include "core/metrics/synchrony.h"

namespace ls {

double sequenceL2(const SampleMatrix& pred, const SampleMatrix& gt) {
    assert(pred.rows() == gt.rows() && pred.cols() == gt.cols());
    return (pred - gt).norm();
}

double sequenceVariation(const SampleMatrix& seq) {
    if (seq.rows() < 2 || seq.cols() == 0)
        return 0.0;
    const Eigen::RowVectorXd mean = seq.colwise().mean();
    return (seq.rowwise() - mean).squaredNorm() / double(seq.rows()) / double(seq.cols());
}

std::vector<double> pooledTlcc(const std::vector<std::vector<double>>& leaders,
                               const std::vector<std::vector<double>>& followers, int maxLag,
                               const std::vector<double>& weights) {
    std::vector<double> out(size_t(std::max(maxLag, 0) + 1), 0.0);
    const size_t n = std::min(leaders.size(), followers.size());
    std::vector<std::vector<double>> a(n), b(n);
    for (size_t s = 0; s < n; ++s) {
        const size_t len = std::min(leaders[s].size(), followers[s].size());
        a[s].assign(leaders[s].begin(), leaders[s].begin() + long(len));
        b[s].assign(followers[s].begin(), followers[s].begin() + long(len));
        double ma = 0, mb = 0;
        for (size_t t = 0; t < len; ++t) {
            ma += a[s][t];
            mb += b[s][t];
        }
        if (len > 0) {
            ma /= double(len);
            mb /= double(len);
        }
        for (size_t t = 0; t < len; ++t) {
            a[s][t] -= ma;
            b[s][t] -= mb;
        }
    }
    for (int lag = 0; lag <= maxLag; ++lag) {
        // Pearson over the pooled pairs (sums, then the correlation of the pooled values).
        double sw = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
        for (size_t s = 0; s < n; ++s) {
            const double w = weights.empty() ? 1.0 : (s < weights.size() ? weights[s] : 0.0);
            if (w <= 0)
                continue;
            for (size_t t = 0; t + size_t(lag) < a[s].size(); ++t) {
                const double x = a[s][t], y = b[s][t + size_t(lag)];
                sw += w;
                sx += w * x;
                sy += w * y;
                sxx += w * x * x;
                syy += w * y * y;
                sxy += w * x * y;
            }
        }
        if (sw < 2)
            continue;
        const double cxx = sxx - sx * sx / sw, cyy = syy - sy * sy / sw, cxy = sxy - sx * sy / sw;
        if (cxx > 1e-300 && cyy > 1e-300)
            out[size_t(lag)] = cxy / std::sqrt(cxx * cyy);
    }
    return out;
}

int tlccOffset(const std::vector<double>& leader, const std::vector<double>& follower, int maxLag,
               int minOverlap) {
    const int len = int(std::min(leader.size(), follower.size()));
    int best = 0;
    double bestR = -2.0;
    for (int lag = -maxLag; lag <= maxLag; ++lag) {
        const int overlap = len - std::abs(lag);
        if (overlap < std::max(minOverlap, 2))
            continue;
        std::vector<double> x(static_cast<size_t>(overlap)), y(static_cast<size_t>(overlap));
        for (int t = 0; t < overlap; ++t) {
            x[size_t(t)] = lag >= 0 ? leader[size_t(t)] : leader[size_t(t - lag)];
            y[size_t(t)] = lag >= 0 ? follower[size_t(t + lag)] : follower[size_t(t)];
        }
        const double r = pearson(x, y);
        // Ties (e.g. a constant series: r = 0 everywhere) go to the smallest |lag|.
        if (r > bestR + 1e-12 ||
            (std::fabs(r - bestR) <= 1e-12 && std::abs(lag) < std::abs(best))) {
            bestR = r;
            best = lag;
        }
    }
    return best;
}

double meanPairwiseDistance(const SampleMatrix& set) {
    if (set.rows() < 2 || set.cols() == 0)
        return 0.0;
    const Eigen::RowVectorXd mean = set.colwise().mean();
    return 2.0 / double(set.rows() - 1) * (set.rowwise() - mean).squaredNorm() / double(set.cols());
}

}  // namespace ls
