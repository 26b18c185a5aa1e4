#include "core/metrics/bootstrap.h"

#include <algorithm>
#include <cmath>

#include "core/base/rng.h"

namespace ls {

Bootstrap::Bootstrap(int items, int resamples, uint64_t seed) : m_items(std::max(items, 0)) {
    Rng rng(mixSeed(seed, 0xb0075'7a9ull));
    m_weights.assign(size_t(std::max(resamples, 0)), std::vector<double>(size_t(m_items), 0.0));
    for (auto& w : m_weights)
        for (int i = 0; i < m_items; ++i)
            w[size_t(rng.uniformInt(0, m_items - 1))] += 1.0;
}

namespace {
double percentile(const std::vector<double>& sorted, double q) {
    if (sorted.empty())
        return std::numeric_limits<double>::quiet_NaN();
    const double pos = q * double(sorted.size() - 1);
    const size_t lo = size_t(std::floor(pos)), hi = std::min(lo + 1, sorted.size() - 1);
    return sorted[lo] + (pos - double(lo)) * (sorted[hi] - sorted[lo]);
}

std::vector<double> finiteSorted(const std::vector<double>& v) {
    std::vector<double> out;
    for (double x : v)
        if (std::isfinite(x))
            out.push_back(x);
    std::sort(out.begin(), out.end());
    return out;
}
}  // namespace

Estimate Bootstrap::interval(double value, const std::vector<double>& replicates, double level) {
    const std::vector<double> s = finiteSorted(replicates);
    const double tail = 0.5 * (1.0 - level);
    return Estimate{value, percentile(s, tail), percentile(s, 1.0 - tail)};
}

bool Bootstrap::significantDifference(const std::vector<double>& a, const std::vector<double>& b,
                                      double level) {
    std::vector<double> d;
    for (size_t i = 0; i < std::min(a.size(), b.size()); ++i)
        d.push_back(a[i] - b[i]);
    const std::vector<double> s = finiteSorted(d);
    if (s.empty())
        return false;
    const double tail = 0.5 * (1.0 - level);
    const double lo = percentile(s, tail), hi = percentile(s, 1.0 - tail);
    return lo > 0 || hi < 0;
}

double weightedMean(const std::vector<double>& values, const std::vector<double>& weights) {
    double sum = 0, total = 0;
    for (size_t i = 0; i < std::min(values.size(), weights.size()); ++i)
        if (std::isfinite(values[i]) && weights[i] > 0) {
            sum += weights[i] * values[i];
            total += weights[i];
        }
    return total > 0 ? sum / total : std::numeric_limits<double>::quiet_NaN();
}

double finiteMean(const std::vector<double>& values) {
    return weightedMean(values, std::vector<double>(values.size(), 1.0));
}

}  // namespace ls
