#include "core/inspect/codeusage.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/base/rng.h"

namespace ls {

double perplexity(const std::vector<int64_t>& counts) {
    const double total = double(std::accumulate(counts.begin(), counts.end(), int64_t(0)));
    if (total <= 0)
        return 0.0;
    double h = 0;
    for (int64_t c : counts)
        if (c > 0) {
            const double p = double(c) / total;
            h -= p * std::log(p);
        }
    return std::exp(h);
}

int pickFromNucleus(const float* p, int codes, double topP, double u) {
    std::vector<int> order(static_cast<size_t>(codes));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return p[a] > p[b]; });
    std::vector<char> in(size_t(codes), 0);
    double mass = 0;
    for (int c : order) {
        in[size_t(c)] = 1;
        mass += p[c];
        if (mass >= topP)
            break;
    }
    double cumulative = 0;
    int last = order.front();
    for (int c = 0; c < codes; ++c) {
        if (!in[size_t(c)])
            continue;
        cumulative += p[c] / mass;
        last = c;
        if (u < cumulative)
            return c;
    }
    return last;
}

CodeUsage computeUsage(int codes, const std::vector<std::vector<int>>& tokens,
                       const SplitDistributions& predicted, double topP, uint64_t seed) {
    CodeUsage u;
    u.encoded.assign(size_t(codes), 0);
    u.predicted.assign(size_t(codes), 0);
    u.meanProbability.assign(size_t(codes), 0.0);
    for (const auto& row : tokens)
        for (int c : row)
            if (c >= 0 && c < codes) {
                ++u.encoded[size_t(c)];
                ++u.encodedWindows;
            }
    const Eigen::Index rows = predicted.probability.rows();
    if (rows > 0 && predicted.probability.cols() == codes) {
        std::vector<float> p(static_cast<size_t>(codes));
        for (Eigen::Index r = 0; r < rows; ++r) {
            for (int c = 0; c < codes; ++c) {
                p[size_t(c)] = predicted.probability(r, c);
                u.meanProbability[size_t(c)] += p[size_t(c)] / double(rows);
            }
            const double uniform = Rng(mixSeed(seed, uint64_t(r))).uniform();
            ++u.predicted[size_t(pickFromNucleus(p.data(), codes, topP, uniform))];
            ++u.predictedWindows;
        }
    }
    u.encodedPerplexity = perplexity(u.encoded);
    u.predictedPerplexity = perplexity(u.predicted);
    const double rareBelow = kRareShare * double(u.encodedWindows) / std::max(codes, 1);
    for (int c = 0; c < codes; ++c) {
        if (u.encoded[size_t(c)] == 0)
            u.dead.push_back(c);
        else if (double(u.encoded[size_t(c)]) < rareBelow)
            u.rare.push_back(c);
    }
    return u;
}

}  // namespace ls
