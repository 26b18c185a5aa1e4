#pragma once

#include <vector>

namespace ls {

// Pearson correlation of two equally long series; 0 when either is constant or empty.
double pearson(const std::vector<double>& a, const std::vector<double>& b);

// Time-lagged cross-correlation: entry L (0..maxLag) is the Pearson correlation of
// leader[t] with follower[t + L], i.e. how well the follower repeats the leader L frames later.
std::vector<double> tlcc(const std::vector<double>& leader, const std::vector<double>& follower,
                         int maxLag);

// The lag with the highest TLCC (the first on ties); -1 for empty input.
int peakLag(const std::vector<double>& tlccCurve);

// Mean over frames of the Euclidean distance between rows of two row-major frames x dims arrays.
double meanL2(const std::vector<float>& a, const std::vector<float>& b, int dims);

}  // namespace ls
