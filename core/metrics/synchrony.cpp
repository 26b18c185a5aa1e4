#include "core/metrics/synchrony.h"

#include <algorithm>
#include <cmath>

namespace ls {

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
    const size_t n = std::min(a.size(), b.size());
    if (n < 2)
        return 0.0;
    double ma = 0, mb = 0;
    for (size_t i = 0; i < n; ++i) {
        ma += a[i];
        mb += b[i];
    }
    ma /= double(n);
    mb /= double(n);
    double sab = 0, saa = 0, sbb = 0;
    for (size_t i = 0; i < n; ++i) {
        const double da = a[i] - ma, db = b[i] - mb;
        sab += da * db;
        saa += da * da;
        sbb += db * db;
    }
    if (saa <= 1e-300 || sbb <= 1e-300)
        return 0.0;
    return sab / std::sqrt(saa * sbb);
}

std::vector<double> tlcc(const std::vector<double>& leader, const std::vector<double>& follower,
                         int maxLag) {
    const int n = int(std::min(leader.size(), follower.size()));
    std::vector<double> out;
    for (int lag = 0; lag <= maxLag && lag < n - 1; ++lag) {
        const std::vector<double> a(leader.begin(), leader.begin() + (n - lag));
        const std::vector<double> b(follower.begin() + lag, follower.begin() + n);
        out.push_back(pearson(a, b));
    }
    return out;
}

int peakLag(const std::vector<double>& curve) {
    if (curve.empty())
        return -1;
    return int(std::max_element(curve.begin(), curve.end()) - curve.begin());
}

double meanL2(const std::vector<float>& a, const std::vector<float>& b, int dims) {
    const size_t rows = std::min(a.size(), b.size()) / size_t(dims);
    if (rows == 0)
        return 0.0;
    double sum = 0;
    for (size_t r = 0; r < rows; ++r) {
        double d2 = 0;
        for (int c = 0; c < dims; ++c) {
            const double d =
                double(a[r * size_t(dims) + size_t(c)]) - b[r * size_t(dims) + size_t(c)];
            d2 += d * d;
        }
        sum += std::sqrt(d2);
    }
    return sum / double(rows);
}

}  // namespace ls
