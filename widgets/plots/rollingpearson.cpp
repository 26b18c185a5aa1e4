#include "widgets/plots/rollingpearson.h"

#include <algorithm>
#include <cmath>

namespace ls::widgets {

std::vector<double> rollingPearson(const std::vector<double>& a, const std::vector<double>& b,
                                   int window) {
    const int n = int(std::min(a.size(), b.size()));
    std::vector<double> out(size_t(n), 0.0);
    if (window < 2 || n < 2)
        return out;
    // Prefix sums of a, b, a^2, b^2, ab (the series are short: doubles keep this exact enough;
    // the mean is removed per window below to avoid cancellation on offset data).
    std::vector<double> sa(size_t(n) + 1), sb(size_t(n) + 1), saa(size_t(n) + 1),
        sbb(size_t(n) + 1), sab(size_t(n) + 1);
    double ma = 0, mb = 0;
    for (int i = 0; i < n; ++i) {
        ma += a[size_t(i)];
        mb += b[size_t(i)];
    }
    ma /= n;
    mb /= n;
    for (int i = 0; i < n; ++i) {
        const double x = a[size_t(i)] - ma, y = b[size_t(i)] - mb;
        sa[size_t(i) + 1] = sa[size_t(i)] + x;
        sb[size_t(i) + 1] = sb[size_t(i)] + y;
        saa[size_t(i) + 1] = saa[size_t(i)] + x * x;
        sbb[size_t(i) + 1] = sbb[size_t(i)] + y * y;
        sab[size_t(i) + 1] = sab[size_t(i)] + x * y;
    }
    for (int t = 0; t < n; ++t) {
        const int lo = std::max(0, t - window / 2);
        const int hi = std::min(n, t - window / 2 + window);
        const double m = hi - lo;
        if (m < 2)
            continue;
        const double x = sa[size_t(hi)] - sa[size_t(lo)], y = sb[size_t(hi)] - sb[size_t(lo)];
        const double vx = saa[size_t(hi)] - saa[size_t(lo)] - x * x / m;
        const double vy = sbb[size_t(hi)] - sbb[size_t(lo)] - y * y / m;
        const double cxy = sab[size_t(hi)] - sab[size_t(lo)] - x * y / m;
        if (vx > 1e-12 && vy > 1e-12)
            out[size_t(t)] = std::clamp(cxy / std::sqrt(vx * vy), -1.0, 1.0);
    }
    return out;
}

}  // namespace ls::widgets
