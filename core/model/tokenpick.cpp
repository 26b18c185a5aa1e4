#include "core/model/tokenpick.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "core/base/rng.h"

namespace ls {

int pickToken(const float* p, int codes, double topP, uint64_t seed) {
    std::vector<int> order(static_cast<size_t>(codes));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return p[a] > p[b]; });
    int best = order.front();
    double bestKey = -std::numeric_limits<double>::infinity();
    double mass = 0;
    for (int c : order) {
        if (p[c] > 0.0f) {
            const double u =
                std::clamp(Rng(mixSeed(seed, uint64_t(c))).uniform(), 1e-300, 1.0 - 1e-16);
            const double key = std::log(double(p[c])) - std::log(-std::log(u));
            if (key > bestKey || (key == bestKey && c < best)) {
                bestKey = key;
                best = c;
            }
        }
        mass += p[c];
        if (mass >= topP)
            break;
    }
    return best;
}

}  // namespace ls
