#pragma once

#include <vector>

#include "core/model/codebook.h"

namespace ls {

// How often each code is chosen over a dataset split (docs/inspector.md, "Usage").
struct CodeUsage {
    std::vector<int64_t> encoded;    // K: codes of the ground-truth listener windows (VQ encoder)
    std::vector<int64_t> predicted;  // K: codes sampled from the predictor, one per predictable
                                     // window (teacher-forced past, temperature + top-p)
    std::vector<double> meanProbability;  // K: predictor probability mass per window, averaged
    int64_t encodedWindows = 0, predictedWindows = 0;       // the sums of the two count vectors
    double encodedPerplexity = 0, predictedPerplexity = 0;  // exp(entropy) of each distribution
    std::vector<int> dead;                                  // codes never chosen by the encoder
    std::vector<int> rare;  // chosen, but in under rareShare / K of the windows
};

// A dead or rare code, by encoder count: rare when 0 < count < rareShare * windows / K.
inline constexpr double kRareShare = 0.2;

// Perplexity exp(-sum p log p) of counts (0 when all counts are 0).
double perplexity(const std::vector<int64_t>& counts);

// Counts codes over `tokens` (encodeListenerSplit) and draws one code per row of `predicted`
// with `temperature` already applied there and nucleus `topP`, by the Generator's rule
// (pickCode, core/model/tokenpick.h; `faceCodes` as the model's vq.faceCodes) from the seed
// (seed, row).
CodeUsage computeUsage(int codes, const std::vector<std::vector<int>>& tokens,
                       const SplitDistributions& predicted, double topP, uint64_t seed,
                       int faceCodes = 0);

}  // namespace ls
