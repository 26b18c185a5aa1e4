#include "core/session/clip.h"

#include <cmath>
#include <filesystem>
#include <future>

#include "core/media/audiodecoder.h"
#include "core/motion/flamejson.h"

namespace ls {

Result<Clip> Clip::load(const ClipSources& sources, Progress& progress) {
    if (sources.audio.empty() && sources.video.empty())
        return makeError(ErrorCode::InvalidArgument,
                         "a clip needs speaker audio: give an audio file or a video with sound");
    Clip clip;
    clip.sources = sources;
    if (!sources.video.empty()) {
        LS_ASSIGN_OR_RETURN(MediaInfo info, probeMedia(sources.video));
        if (!info.hasVideo)
            return makeError(ErrorCode::NotFound, sources.video + ": no video stream");
        if (sources.audio.empty() && !info.hasAudio)
            return makeError(ErrorCode::NotFound, sources.video +
                                                      ": no audio stream; choose an audio "
                                                      "file for the clip");
        clip.video = std::move(info);
    }
    const std::string audioPath = sources.audio.empty() ? sources.video : sources.audio;
    // The motion tracks are parsed while the audio decodes (a long clip's JSON track takes as
    // long as its audio); their length is checked against the audio afterwards.
    const auto readTrack = [](const std::string& path) {
        return std::async(std::launch::async, [path]() { return readMotionFile(path); });
    };
    std::future<Result<MotionSequence>> speaker, truth;
    if (!sources.speakerMotion.empty())
        speaker = readTrack(sources.speakerMotion);
    if (!sources.groundTruth.empty())
        truth = readTrack(sources.groundTruth);
    LS_ASSIGN_OR_RETURN(clip.audio,
                        decodeAudio(audioPath, kModelSampleRate, progress, kMaxClipSeconds));
    clip.frames = int(std::lround(clip.audio.durationSeconds() * kDefaultFps));
    if (clip.frames < 1)
        return makeError(ErrorCode::Value, audioPath + ": the audio is shorter than one frame");
    if (speaker.valid()) {
        LS_ASSIGN_OR_RETURN(MotionSequence read, speaker.get());
        LS_ASSIGN_OR_RETURN(MotionSequence m, fitMotionTrack(read, sources.speakerMotion,
                                                             "speaker motion", clip.frames));
        clip.speakerMotion = std::move(m);
    }
    if (truth.valid()) {
        LS_ASSIGN_OR_RETURN(MotionSequence read, truth.get());
        LS_ASSIGN_OR_RETURN(MotionSequence m, fitMotionTrack(read, sources.groundTruth,
                                                             "ground-truth listener", clip.frames));
        clip.groundTruth = std::move(m);
    }
    return clip;
}

std::string Clip::name() const {
    const std::string& path = sources.video.empty() ? sources.audio : sources.video;
    return std::filesystem::path(path).stem().string();
}

}  // namespace ls
