#include "core/inspect/codeusage.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/base/rng.h"
#include "core/model/tokenpick.h"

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

CodeUsage computeUsage(int codes, const std::vector<std::vector<int>>& tokens,
                       const SplitDistributions& predicted, double topP, uint64_t seed,
                       int faceCodes) {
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
            ++u.predicted[size_t(
                pickCode(p.data(), codes, faceCodes, topP, mixSeed(seed, uint64_t(r))))];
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
