#include "core/session/modelchoice.h"

#include <filesystem>

#include "core/model/modelbundle.h"

namespace ls {

namespace {

Result<bool> readsSpeakerMotion(const std::string& path) {
    auto bundle = ModelBundle::load(path);
    if (!bundle.ok())
        return bundle.error();
    return (*bundle)->config().predictor.speakerInput != SpeakerInput::Audio;
}

std::string fileName(const std::string& path) {
    return std::filesystem::path(path).filename().string();
}

}  // namespace

Result<ModelChoice> chooseModelForClip(bool clipHasSpeakerMotion, const std::string& preferred,
                                       const std::string& audioOnlyFallback) {
    if (clipHasSpeakerMotion)
        return ModelChoice{preferred, false};
    auto needsMotion = readsSpeakerMotion(preferred);
    if (!needsMotion.ok())
        return needsMotion.error();
    if (!*needsMotion)
        return ModelChoice{preferred, false};
    const std::string need =
        "The clip has no speaker motion track and the model " + fileName(preferred) + " needs one";
    if (audioOnlyFallback.empty() || !std::filesystem::exists(audioOnlyFallback))
        return makeError(ErrorCode::Mismatch,
                         need +
                             ". Add a speaker motion file (speaker.json beside the clip, or in "
                             "Open Clip), or choose an audio-only model.");
    auto fallbackNeedsMotion = readsSpeakerMotion(audioOnlyFallback);
    if (!fallbackNeedsMotion.ok())
        return fallbackNeedsMotion.error();
    if (*fallbackNeedsMotion)
        return makeError(ErrorCode::Mismatch, need + ", and so does the audio-only fallback " +
                                                  fileName(audioOnlyFallback) + ".");
    return ModelChoice{audioOnlyFallback, true};
}

}  // namespace ls
