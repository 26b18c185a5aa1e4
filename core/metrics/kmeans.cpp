#include "core/metrics/kmeans.h"

#include <cmath>
#include <limits>

#include "core/base/rng.h"

namespace ls {

namespace {

double squaredDistance(const double* a, const double* b, int d) {
    double s = 0;
    for (int i = 0; i < d; ++i) {
        const double t = a[i] - b[i];
        s += t * t;
    }
    return s;
}

struct Fit {
    SampleMatrix centres;
    double inertia = std::numeric_limits<double>::infinity();
};

Fit fitOnce(const SampleMatrix& x, int k, int maxIterations, Rng& rng) {
    const int n = int(x.rows()), d = int(x.cols());
    Fit f;
    f.centres.resize(k, d);
    // k-means++: the first centre uniformly, each next one with probability proportional to the
    // squared distance to the nearest chosen centre.
    std::vector<double> nearest(size_t(n), std::numeric_limits<double>::infinity());
    int chosen = int(rng.uniformInt(0, n - 1));
    for (int c = 0; c < k; ++c) {
        f.centres.row(c) = x.row(chosen);
        double total = 0;
        for (int i = 0; i < n; ++i) {
            nearest[size_t(i)] = std::min(
                nearest[size_t(i)], squaredDistance(x.row(i).data(), f.centres.row(c).data(), d));
            total += nearest[size_t(i)];
        }
        if (c + 1 == k)
            break;
        if (total <= 0) {  // fewer distinct points than k: duplicate a centre
            chosen = int(rng.uniformInt(0, n - 1));
            continue;
        }
        double u = rng.uniform() * total;
        chosen = n - 1;
        for (int i = 0; i < n; ++i) {
            u -= nearest[size_t(i)];
            if (u < 0) {
                chosen = i;
                break;
            }
        }
    }
    std::vector<int> label(size_t(n), -1);
    for (int it = 0; it < maxIterations; ++it) {
        bool changed = false;
        double inertia = 0;
        for (int i = 0; i < n; ++i) {
            int best = 0;
            double bestD = std::numeric_limits<double>::infinity();
            for (int c = 0; c < k; ++c) {
                const double dist = squaredDistance(x.row(i).data(), f.centres.row(c).data(), d);
                if (dist < bestD) {
                    bestD = dist;
                    best = c;
                }
            }
            inertia += bestD;
            if (label[size_t(i)] != best) {
                label[size_t(i)] = best;
                changed = true;
            }
        }
        f.inertia = inertia;
        if (!changed)
            break;
        SampleMatrix sum = SampleMatrix::Zero(k, d);
        std::vector<int> count(size_t(k), 0);
        for (int i = 0; i < n; ++i) {
            sum.row(label[size_t(i)]) += x.row(i);
            ++count[size_t(label[size_t(i)])];
        }
        for (int c = 0; c < k; ++c)
            if (count[size_t(c)] > 0)  // an empty cluster keeps its centre
                f.centres.row(c) = sum.row(c) / double(count[size_t(c)]);
    }
    return f;
}

}  // namespace

Result<KMeans> KMeans::fit(const SampleMatrix& points, int k, const Options& options) {
    if (k < 1)
        return makeError(ErrorCode::InvalidArgument,
                         "k-means: k must be at least 1, got " + std::to_string(k));
    if (points.rows() < k)
        return makeError(ErrorCode::InvalidArgument,
                         "k-means: " + std::to_string(points.rows()) +
                             " points are fewer than k = " + std::to_string(k));
    if (!points.allFinite())
        return makeError(ErrorCode::Value, "k-means: the points hold NaN or Inf");
    Rng rng(options.seed);
    Fit best;
    for (int r = 0; r < std::max(1, options.restarts); ++r) {
        Fit f = fitOnce(points, k, std::max(1, options.maxIterations), rng);
        if (f.inertia < best.inertia)
            best = std::move(f);
    }
    KMeans km;
    km.m_centres = std::move(best.centres);
    km.m_inertia = best.inertia;
    return km;
}

int KMeans::assign(const double* row) const {
    int best = 0;
    double bestD = std::numeric_limits<double>::infinity();
    for (int c = 0; c < k(); ++c) {
        const double dist = squaredDistance(row, m_centres.row(c).data(), dims());
        if (dist < bestD) {
            bestD = dist;
            best = c;
        }
    }
    return best;
}

std::vector<int> KMeans::assign(const SampleMatrix& points) const {
    std::vector<int> ids(size_t(points.rows()));
    for (Eigen::Index i = 0; i < points.rows(); ++i)
        ids[size_t(i)] = assign(points.row(i).data());
    return ids;
}

double shannonIndex(const std::vector<double>& histogram) {
    double total = 0;
    for (double h : histogram)
        total += std::max(h, 0.0);
    if (total <= 0)
        return 0.0;
    double h = 0;
    for (double c : histogram)
        if (c > 0) {
            const double p = c / total;
            h -= p * std::log(p);
        }
    return std::max(h, 0.0);
}

void accumulateHistogram(const std::vector<int>& ids, int k, double weight,
                         std::vector<double>& histogram) {
    if (int(histogram.size()) < k)
        histogram.resize(size_t(k), 0.0);
    for (int id : ids)
        if (id >= 0 && id < k)
            histogram[size_t(id)] += weight;
}

}  // namespace ls
