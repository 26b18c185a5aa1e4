#include "core/motion/smoothing.h"

#include <cmath>
#include <vector>

namespace ls {

namespace {
// OpenCV's BORDER_REFLECT_101: ... 2 1 | 0 1 2 ... n-1 | n-2 n-3 ...
int reflect101(int i, int n) {
    if (n == 1)
        return 0;
    while (i < 0 || i >= n)
        i = i < 0 ? -i : 2 * (n - 1) - i;
    return i;
}
}  // namespace

MotionMatrix bilateralSmooth(const MotionMatrix& motion, const BilateralParams& params) {
    const int n = int(motion.rows());
    const int radius = std::max(params.diameter / 2, 0);
    if (n == 0 || radius == 0)
        return motion;
    std::vector<double> spaceWeight(size_t(2 * radius + 1));
    for (int k = -radius; k <= radius; ++k)
        spaceWeight[size_t(k + radius)] =
            std::exp(-double(k * k) / (2 * params.sigmaSpace * params.sigmaSpace));
    const double colorScale = -1.0 / (2 * params.sigmaColor * params.sigmaColor);
    MotionMatrix out(n, kMotionDims);
    for (int c = 0; c < kMotionDims; ++c) {
        for (int t = 0; t < n; ++t) {
            const double center = motion(t, c);
            double sum = 0, weight = 0;
            for (int k = -radius; k <= radius; ++k) {
                const double v = motion(reflect101(t + k, n), c);
                const double w = spaceWeight[size_t(k + radius)] *
                                 std::exp((v - center) * (v - center) * colorScale);
                sum += w * v;
                weight += w;
            }
            out(t, c) = float(sum / weight);
        }
    }
    return out;
}

MotionSequence bilateralSmooth(const MotionSequence& motion, const BilateralParams& params) {
    return MotionSequence(bilateralSmooth(motion.data(), params), motion.fps());
}

}  // namespace ls
