#pragma once

#include <string>

#include "core/base/result.h"

namespace ls {

// Which model generates a clip's listener. A predictor that reads the speaker's motion cannot run
// on a clip without a speaker motion track; such a clip needs an audio-only model.
struct ModelChoice {
    std::string path;  // the bundle to generate with
    bool fellBack =
        false;  // the preferred model needs speaker motion; `path` is the audio-only one
};

// `preferred` when it can generate the clip; otherwise `audioOnlyFallback` (empty: none offered).
// Errors name the model: `preferred` (or the fallback) does not load; the clip has no speaker
// motion and neither model listens to audio alone (ErrorCode::Mismatch).
Result<ModelChoice> chooseModelForClip(bool clipHasSpeakerMotion, const std::string& preferred,
                                       const std::string& audioOnlyFallback = {});

}  // namespace ls
