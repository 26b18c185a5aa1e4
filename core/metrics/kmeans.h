#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/base/result.h"
#include "core/metrics/crossproduct.h"

namespace ls {

// k-means (Lloyd's algorithm with k-means++ seeding, seeded and deterministic) over row vectors,
// for the paper's SI metric: clusters are fitted on training-set frames (k = 15 over the 50
// expression coefficients, k = 9 over the 3 rotation values) and predicted frames are assigned
// to the nearest centre.
class KMeans final {
public:
    struct Options {
        int maxIterations = 100;
        int restarts = 3;  // independent k-means++ seedings; the lowest inertia wins
        uint64_t seed = 1;
    };

    // Fits k centres to the rows of `points`. InvalidArgument when k < 1 or there are fewer
    // rows than k; Value when a value is not finite.
    static Result<KMeans> fit(const SampleMatrix& points, int k, const Options& options);
    static Result<KMeans> fit(const SampleMatrix& points, int k) { return fit(points, k, {}); }

    int k() const { return int(m_centres.rows()); }
    int dims() const { return int(m_centres.cols()); }
    const SampleMatrix& centres() const { return m_centres; }
    // Sum of squared distances of the training rows to their centres.
    double inertia() const { return m_inertia; }

    // Nearest centre (the lowest index on ties) of one row of dims() values.
    int assign(const double* row) const;
    std::vector<int> assign(const SampleMatrix& points) const;

private:
    SampleMatrix m_centres;
    double m_inertia = 0.0;
};

// Shannon index (entropy in nats) of a histogram of non-negative counts/weights: -sum p log p.
// 0 for an empty or single-bin histogram; log(k) for a uniform one over k bins.
double shannonIndex(const std::vector<double>& histogram);

// Histogram of cluster ids 0..k-1 (ids outside are ignored), each id weighted by `weight`.
void accumulateHistogram(const std::vector<int>& ids, int k, double weight,
                         std::vector<double>& histogram);

}  // namespace ls
