#include "core/render/performancevideo.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "core/media/imageops.h"
#include "core/media/videoreader.h"
#include "core/media/videowriter.h"
#include "core/render/facerenderer.h"

namespace ls {

Result<PerformanceVideoSummary> renderPerformanceVideo(const FaceModel& face,
                                                       const MotionSequence& motion,
                                                       const PerformanceVideoSettings& settings,
                                                       const std::string& out, Progress& progress) {
    if (motion.empty())
        return makeError(ErrorCode::Value, out + ": the motion has no frames to render");
    LS_TRY(motion.checkFinite(out));
    const double fps = settings.fps > 0 ? settings.fps : motion.fps();
    // One motion frame per output frame, interpolated at the output times.
    const MotionSequence timed = motion.resampled(fps);
    const int frames = timed.frames();

    RenderSettings renderSettings;
    renderSettings.width = settings.width;
    renderSettings.height = settings.height;
    LS_ASSIGN_OR_RETURN(auto renderer, FaceRenderer::create(face, renderSettings));

    std::optional<VideoReader> speaker;
    SideBySideLayout layout;
    VideoWriterSettings writerSettings;
    writerSettings.width = settings.width;
    writerSettings.height = settings.height;
    if (!settings.speakerVideo.empty()) {
        LS_ASSIGN_OR_RETURN(VideoReader reader, VideoReader::open(settings.speakerVideo));
        speaker.emplace(std::move(reader));
        layout =
            sideBySideLayout(speaker->width(), speaker->height(), settings.width, settings.height);
        writerSettings.width = layout.width;
        writerSettings.height = layout.height;
    }
    writerSettings.fps = fps;
    writerSettings.crf = settings.crf;
    writerSettings.preset = settings.preset;
    writerSettings.audioPath = settings.audioPath;
    // The writer's partial file is removed when it is destroyed unfinished, so an error or a
    // cancel never leaves a half file at `out`.
    LS_ASSIGN_OR_RETURN(VideoWriter writer, VideoWriter::open(out, writerSettings));

    const auto start = std::chrono::steady_clock::now();
    std::optional<VideoFrame> speakerFrame;
    int64_t speakerIndex = -1;
    for (int t = 0; t < frames; ++t) {
        if (progress.isCancelled())
            return makeError(ErrorCode::Cancelled, out + ": render cancelled after " +
                                                       std::to_string(t) + " of " +
                                                       std::to_string(frames) + " frames");
        const double seconds = double(t) / fps;
        LS_ASSIGN_OR_RETURN(RgbaImage image, renderer->renderFrame(timed.data().row(t).data()));
        if (speaker) {
            // The speaker frame on screen at this time; past the video's end its last frame
            // stays. Sequential targets decode forward without seeking.
            const int64_t want = int64_t(std::floor(seconds * speaker->fps() + 1e-6));
            if (want != speakerIndex) {
                auto next = speaker->frameAtTime(seconds);
                if (next.ok())
                    speakerFrame = std::move(*next);
                else if (next.error().code != ErrorCode::NotFound)
                    return next.error();
                speakerIndex = want;
            }
            auto composed =
                composeSideBySide(speakerFrame ? &*speakerFrame : nullptr, image, layout);
            if (!composed.ok())
                return makeError(composed.error().code, out + ": " + composed.error().message);
            LS_TRY(writer.write(*composed));
        } else {
            LS_TRY(writer.write(image));
        }
        progress.update(t + 1, frames, "rendering");
    }
    LS_TRY(writer.finish());
    PerformanceVideoSummary summary;
    summary.frames = frames;
    summary.width = writer.encodedWidth();
    summary.height = writer.encodedHeight();
    summary.fps = fps;
    summary.hasAudio = writer.hasAudio();
    summary.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return summary;
}

}  // namespace ls
