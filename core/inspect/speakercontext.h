#pragma once

#include <vector>

#include "core/model/codebook.h"
#include "core/motion/l2ldataset.h"

namespace ls {

// A dataset window in which the predictor favours a code (docs/inspector.md, "Contexts").
struct SpeakerContext {
    int sequence = 0, window = 0;  // in the split
    float probability = 0;         // p(code | context)
    int groundTruth = -1;          // the listener's encoded code at that window
    double audioEnergy = 0;  // mean speaker mel feature over the predicted window's audio frames
    bool pause = false;      // audioEnergy below the split's pause threshold
    double speakerPitchRange = 0, speakerJawRange = 0;  // speaker motion over the context, rad
};

// Per-window speaker energy over the split, and the pause threshold: the 25th percentile of the
// energies of all predictable windows (quiet windows are pauses in the synthetic corpus and
// in conversation alike).
struct EnergyTable {
    std::vector<double> energy;  // one per row of the SplitDistributions
    double pauseThreshold = 0;
};
EnergyTable computeEnergies(const L2LSplit& split, const SplitDistributions& distributions);

// The `count` rows of `distributions` with the highest probability of `code`, best first.
std::vector<SpeakerContext> topContexts(int code, int count, const L2LSplit& split,
                                        const SplitDistributions& distributions,
                                        const std::vector<std::vector<int>>& tokens,
                                        const EnergyTable& energies);

}  // namespace ls
