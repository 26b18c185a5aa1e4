#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace ls {

// A value with its bootstrap percentile confidence interval. NaN fields: not defined (e.g. a
// correlation of a constant prediction).
struct Estimate {
    double value = std::numeric_limits<double>::quiet_NaN();
    double low = std::numeric_limits<double>::quiet_NaN();
    double high = std::numeric_limits<double>::quiet_NaN();
};

// Nonparametric bootstrap over the n test items: resample r draws n items with replacement
// (seeded), represented as a multiplicity per item, so that every metric can be recomputed as a
// weighted statistic. The same resamples are used for every method, which makes differences
// between methods paired.
class Bootstrap final {
public:
    Bootstrap(int items, int resamples, uint64_t seed);

    int items() const { return m_items; }
    int resamples() const { return int(m_weights.size()); }
    // Multiplicities of resample r (items() values summing to items()).
    const std::vector<double>& weights(int r) const { return m_weights[std::size_t(r)]; }

    // Percentile interval at `level` (0.95: the 2.5th and 97.5th percentiles) of the replicates
    // around `value`; NaN replicates are skipped (all NaN: NaN bounds).
    static Estimate interval(double value, const std::vector<double>& replicates,
                             double level = 0.95);
    // True when the percentile interval of the paired differences a_r - b_r excludes zero.
    static bool significantDifference(const std::vector<double>& a, const std::vector<double>& b,
                                      double level = 0.95);

private:
    int m_items = 0;
    std::vector<std::vector<double>> m_weights;
};

// sum w_i x_i / sum w_i over the finite values; NaN when no weight remains.
double weightedMean(const std::vector<double>& values, const std::vector<double>& weights);
// The plain mean of the finite values; NaN when none.
double finiteMean(const std::vector<double>& values);

}  // namespace ls
