#include "core/session/clip.h"

#include <cmath>
#include <filesystem>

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
    LS_ASSIGN_OR_RETURN(clip.audio, decodeAudio(audioPath, kModelSampleRate, progress));
    clip.frames = int(std::lround(clip.audio.durationSeconds() * kDefaultFps));
    if (clip.frames < 1)
        return makeError(ErrorCode::Value, audioPath + ": the audio is shorter than one frame");
    if (!sources.speakerMotion.empty()) {
        LS_ASSIGN_OR_RETURN(MotionSequence m,
                            readMotionTrack(sources.speakerMotion, "speaker motion", clip.frames));
        clip.speakerMotion = std::move(m);
    }
    if (!sources.groundTruth.empty()) {
        LS_ASSIGN_OR_RETURN(
            MotionSequence m,
            readMotionTrack(sources.groundTruth, "ground-truth listener", clip.frames));
        clip.groundTruth = std::move(m);
    }
    return clip;
}

std::string Clip::name() const {
    const std::string& path = sources.video.empty() ? sources.audio : sources.video;
    return std::filesystem::path(path).stem().string();
}

}  // namespace ls
