#pragma once

#include <vector>

namespace ls::widgets {

// Rolling Pearson correlation for the synchrony plot: entry t is ls::pearson of a and b over
// the frames [t - window / 2, t - window / 2 + window) clipped to the series, so it is centred
// on t. Length min(a.size(), b.size()); window < 2 gives zeros. O(n) (running sums).
std::vector<double> rollingPearson(const std::vector<double>& a, const std::vector<double>& b,
                                   int window);

}  // namespace ls::widgets
