#pragma once

#include <vector>

#include "core/metrics/crossproduct.h"

namespace ls {

// Metrics on one or many motion sequences, each a T x d matrix (frames x dims, e.g. the 50
// expression coefficients or the 3 rotation values). Pure functions; no units are converted.

// L2 to ground truth: the Euclidean (Frobenius) norm of pred - gt over the whole T x d sequence.
// Shapes must match (assert).
double sequenceL2(const SampleMatrix& pred, const SampleMatrix& gt);

// Variation: the variance over time of each dimension (divisor T), averaged over dimensions.
// 0 for fewer than 2 frames.
double sequenceVariation(const SampleMatrix& seq);

// Pooled time-lagged cross-correlation over many sequence pairs: entry L (0..maxLag) is the
// Pearson correlation over all pairs (leader_s[t], follower_s[t + L]) of all sequences s, each
// sequence first centred on its own mean, pair s weighted by weights[s] (empty: all 1). Pooling
// keeps long lags meaningful for short (64-frame) sequences, where a single sequence has only
// T - L overlapping frames. Entries without pairs or variance are 0.
std::vector<double> pooledTlcc(const std::vector<std::vector<double>>& leaders,
                               const std::vector<std::vector<double>>& followers, int maxLag,
                               const std::vector<double>& weights = {});

// Signed offset of the strongest correlation between leader and follower over lags
// -maxLag..maxLag (positive: the follower lags behind); each lag needs at least `minOverlap`
// frames. 0 when no lag has variance.
int tlccOffset(const std::vector<double>& leader, const std::vector<double>& follower, int maxLag,
               int minOverlap = 8);

// Mean pairwise squared distance per value between the rows of `set` (n x D), i.e. the mean
// over pairs i != j of |x_i - x_j|^2 / D, computed in O(nD) as 2/(n-1) sum |x_i - mean|^2 / D.
// 0 for fewer than 2 rows.
double meanPairwiseDistance(const SampleMatrix& set);

}  // namespace ls
