#pragma once

// The plain data of a listener performance's token track, shared by the model, the session, the
// studio and its widgets: no behaviour beyond equality and the resample seed rule.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/base/rng.h"
#include "core/types/sizes.h"

namespace ls {

// Where a window's token came from.
enum class TokenOrigin { Sampled, Take, Manual };

// One window (8 frames) of the listener performance.
struct TokenEntry {
    int code = -1;             // codebook index (-1 before generation, and for NoVQ models)
    float probability = 0.0f;  // p(code) under the window's distribution after temperature
    bool pinned = false;       // pinned windows never change
    uint64_t seed = 0;         // the window's own seed; its uniform draw follows from it
    TokenOrigin origin = TokenOrigin::Sampled;

    bool operator==(const TokenEntry& o) const {
        return code == o.code && probability == o.probability && pinned == o.pinned &&
               seed == o.seed && origin == o.origin;
    }
    bool operator!=(const TokenEntry& o) const { return !(*this == o); }
};

// Steering by intent (docs/studio.md, "Steering"): what a window's distribution can be
// reweighted toward (positive strength) or away from (negative).
enum class Intent { Nod, Smile, Brow, Calm };
inline constexpr int kIntents = 4;
inline constexpr const char* kIntentNames[kIntents] = {"nod", "smile", "brow", "calm"};
inline constexpr double kMaxSteer = 3.0;  // |strength| at most
// The Intent of a name in kIntentNames, -1 for another name.
inline int intentFromName(const std::string& name) {
    for (int i = 0; i < kIntents; ++i)
        if (name == kIntentNames[i])
            return i;
    return -1;
}

// Per code of a codebook, robust z-scores over the codebook (core/inspect/codesteering.h): K
// rows of {head pitch, smile, brow raise, calm}. Nod steering uses the pitch column relative to
// the previous window's code; the others are the intent's score itself.
using SteeringScores = std::vector<std::array<float, kIntents>>;

// How one window is sampled; a model's defaults are its config's `sampling` section.
struct SamplingParams {
    double temperature = 0.7;
    double topP = 0.9;
    // Classifier-free guidance scale g: logits = null + g * (speaker - null) before
    // temperature. 1 = plain; a model trained without predictor.speaker_dropout ignores other
    // values (it has no null-speaker distribution).
    double guidance = 1.0;
    // Steering strengths per Intent: the guided logits get sum_i steer[i] * score_i(code)
    // before temperature and top-p (SteeringScores). All 0: none.
    std::array<double, kIntents> steer{};

    bool steered() const {
        for (double s : steer)
            if (s != 0.0)
                return true;
        return false;
    }
    bool operator==(const SamplingParams& o) const {
        return temperature == o.temperature && topP == o.topP && guidance == o.guidance &&
               steer == o.steer;
    }
    bool operator!=(const SamplingParams& o) const { return !(*this == o); }
};

// A candidate for one window, not committed.
struct Take {
    int code = -1;
    float probability = 0.0f;
    uint64_t seed = 0;
};

// What asks for a window to be sampled again.
enum class Resample {
    Window,       // Resample on one window (Generator::resample)
    AllUnpinned,  // Resample All Unpinned (Session::resampleAllUnpinned)
};

// A resampled window's next seed. It follows from the current seed alone, so a saved project
// resamples on exactly as it would have without the save; the two ways draw different tokens.
inline uint64_t resampledSeed(uint64_t seed, Resample how) {
    return mixSeed(seed, how == Resample::Window ? 0x7f4a7c159e3779b9ull : 0xa11'5eedull);
}

}  // namespace ls
