#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/base/progress.h"
#include "core/eval/listenermethod.h"
#include "core/model/modelbundle.h"
#include "core/motion/l2ldataset.h"

namespace ls {

// The paper's baselines (Table 1), all with the ListenerMethod interface. Every one is fitted on
// (or draws from) the training split only; the randomised ones are seeded, so a run is
// reproducible. docs/evaluation.md describes each.
//
// names:  nn_motion          nearest training speaker-motion sequence (L2 over the 56 columns,
//                            normalised by the training speaker std) -> its listener
//         nn_audio           nearest training sequence in an audio embedding (VGGish is not
//                            available: the log-mel pooled to 16 x 32 and standardised) -> its
//                            listener
//         random             a random training listener sequence
//         median             the per-column median training listener frame, held
//         mirror             the speaker's motion, bilateral-smoothed
//         delayed_mirror     the same, delayed by `delayFrames` (the TLCC-optimal lag found on
//                            the training set; the first frames hold the first smoothed frame)
//         random_expression  a random face every frame: each column drawn independently from a
//                            normal with the training listener's per-column mean and std
//         random_walk        a uniformly random codebook index every 8-frame window, decoded by
//                            the model's VQ decoder (needs a VQ bundle)
std::vector<std::string> baselineNames();
// The table label of a baseline name ("nn_motion" -> "NN motion"); the name itself if unknown.
std::string baselineLabel(const std::string& name);

struct BaselineContext {
    std::shared_ptr<const L2LSplit> train;  // with audio unless nn_audio is not used
    uint64_t seed = 1;
    int delayFrames = 17;
    std::shared_ptr<const ModelBundle> model;  // for random_walk
};

// InvalidArgument for an unknown name; NotFound when the context lacks what the baseline needs
// (no training audio for nn_audio, no VQ model for random_walk); Value for an empty training set.
Result<std::unique_ptr<ListenerMethod>> makeBaseline(const std::string& name,
                                                     const BaselineContext& context);

// The pooled speaker -> listener TLCC (lags 0..maxLag, sequencemetrics.h pooledTlcc) of
// `signal` (the lip curvature) over the training sequences; max(0, peakLag) of it is the
// Delayed Mirror delay. Errors name the training sequence whose signal failed; Cancelled when
// `progress` asks.
Result<std::vector<double>> trainingSynchronyTlcc(
    const L2LSplit& train,
    const std::function<Result<std::vector<double>>(const MotionSequence&)>& signal, int maxLag,
    Progress& progress = nullProgress());

}  // namespace ls
