#pragma once

#include <optional>
#include <string>

#include "core/audio/audiobuffer.h"
#include "core/base/progress.h"
#include "core/base/result.h"
#include "core/media/mediainfo.h"
#include "core/motion/motionsequence.h"

namespace ls {

// The files a clip is made of. Only the speaker's audio is required: it comes from `audio`, or
// from the audio stream of `video` when `audio` is empty.
struct ClipSources {
    std::string audio;          // any media file FFmpeg decodes (wav, mp3, mp4, ...)
    std::string video;          // optional speaker video
    std::string speakerMotion;  // optional speaker motion track (.npy or FLAME .json)
    std::string groundTruth;    // optional ground-truth listener (.npy or FLAME .json)
};

// A loaded speaker clip: audio at the model rate, its length in motion frames (30 fps) and the
// optional tracks. Immutable once loaded; sessions share it.
struct Clip {
    ClipSources sources;
    AudioBuffer audio;  // mono, kModelSampleRate
    int frames = 0;     // round(audio duration * 30)
    std::optional<MediaInfo> video;
    std::optional<MotionSequence> speakerMotion;
    std::optional<MotionSequence> groundTruth;

    // Loads and validates every source. Errors name the file: Io / Format from the decoders,
    // NotFound when neither `audio` nor `video` gives an audio stream ("x.mp4: no audio stream;
    // choose an audio file for the clip"), Mismatch when a motion track's length differs from
    // the audio by more than one second, Value for non-finite motion. Cancellable.
    static Result<Clip> load(const ClipSources& sources, Progress& progress = nullProgress());

    // The clip's display name: the stem of the video or audio file.
    std::string name() const;
    double durationSeconds() const { return frames / kDefaultFps; }
};

}  // namespace ls
