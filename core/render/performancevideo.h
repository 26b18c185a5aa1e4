#pragma once

#include <string>

#include "core/base/progress.h"
#include "core/base/result.h"
#include "core/face/facemodel.h"
#include "core/motion/motionsequence.h"

namespace ls {

// A listener performance rendered to an H.264 MP4: every output frame poses the motion (linearly
// interpolated at the output time) on a face and renders it offscreen (FaceRenderer), optionally
// beside the speaker video (frame-synchronised, letterboxed) and with an audio track.
struct PerformanceVideoSettings {
    int width = 512, height = 512;  // the listener render; the speaker video sets the output
    double fps = 0;                 // 0: the motion's frame rate
    int crf = 20;
    std::string preset = "veryfast";
    std::string speakerVideo;  // optional: shown on the left
    std::string audioPath;     // optional: any media file with an audio stream, trimmed/padded
};

struct PerformanceVideoSummary {
    int frames = 0;
    int width = 0, height = 0;  // encoded size
    double fps = 0;
    bool hasAudio = false;
    double seconds = 0;  // wall time of the render
};

// Writes `out` (.mp4; .mov and .mkv also work). Progress counts frames; a cancelled render
// returns Cancelled and leaves no file at `out` (nor a partial one). Errors name the file:
// an empty or non-finite motion (Value), a size outside 16..4096 (InvalidArgument), no X
// display (Unsupported), unreadable speaker video or audio, encoder and disk errors.
// Needs an X display (Xvfb); safe on a worker thread (it opens its own X connection).
Result<PerformanceVideoSummary> renderPerformanceVideo(const FaceModel& face,
                                                       const MotionSequence& motion,
                                                       const PerformanceVideoSettings& settings,
                                                       const std::string& out, Progress& progress);

}  // namespace ls
