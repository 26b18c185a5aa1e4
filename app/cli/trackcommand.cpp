// listener-cli track: speaker motion from any talking-head video (core/track: dlib landmarks
// fitted to the 56-column motion with a face model), written as FLAME sequence JSON.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/cli/cliprogress.h"
#include "app/cli/commands.h"
#include "app/cli/faceoption.h"
#include "core/media/imageops.h"
#include "core/media/videowriter.h"
#include "core/motion/flamejson.h"
#include "core/track/speakertracker.h"
#include "core/track/trackoverlay.h"

namespace fs = std::filesystem;

namespace ls::cli {

namespace {

struct Options {
    std::string video, out, face = "proxy", debugVideo;
    double focal = 0.0;
    int redetect = 30;
    bool noSmoothing = false;
};

int fail(const std::string& message) {
    std::fprintf(stderr, "listener-cli track: %s\n", message.c_str());
    return 1;
}

// Decodes the video again and draws the tracking result on every frame.
Status writeDebugVideo(const std::string& path, const SpeakerTrack& track,
                       const MotionFitter& fitter, Progress& progress) {
    LS_ASSIGN_OR_RETURN(VideoReader reader, VideoReader::open(track.source));
    VideoWriterSettings ws;
    ws.width = track.width;
    ws.height = track.height;
    ws.fps = track.fps;
    LS_ASSIGN_OR_RETURN(VideoWriter writer, VideoWriter::open(path, ws));
    const TrackOverlay overlay(fitter);
    const int n = int(track.frames.size());
    for (int t = 0; t < n; ++t) {
        if (progress.isCancelled())
            return makeError(ErrorCode::Cancelled, path + ": cancelled");
        Result<VideoFrame> frame = reader.readNext();
        if (!frame.ok()) {
            if (frame.error().code == ErrorCode::NotFound)
                break;
            return frame.error();
        }
        overlay.draw(*frame, track, t);
        LS_TRY(writer.write(toRgba(*frame)));
        progress.update(t + 1, n, "debug video");
    }
    return writer.finish();
}

int runTrack(const Options& o) {
    auto face = loadFaceOption(o.face);
    if (!face.ok())
        return fail(face.error().message);
    if (const fs::path dir = fs::path(o.out).parent_path(); !dir.empty() && !fs::is_directory(dir))
        return fail(o.out + ": output folder " + dir.string() + " does not exist");
    TrackerSettings settings;
    settings.focalPx = o.focal;
    settings.redetectInterval = o.redetect;
    settings.smoothing = !o.noSmoothing;
    auto tracker = SpeakerTracker::create(**face, settings);
    if (!tracker.ok())
        return fail(tracker.error().message);
    CliProgress progress;
    auto track = (*tracker)->trackVideo(o.video, progress);
    if (!track.ok())
        return fail(track.error().message);
    std::printf("tracked %s: %zu frames %dx%d at %.3g fps with face '%s'\n", o.video.c_str(),
                track->frames.size(), track->width, track->height, track->fps, track->face.c_str());
    std::printf("  speed: %.1f frames/s (%.2f s), %d whole-frame detector searches\n",
                track->framesPerSecond, track->seconds, track->fullSearches);
    std::printf(
        "  coverage %.1f%% (missing frames filled smoothly), detector found the face in "
        "%.1f%% of the frames it searched\n",
        100 * track->coverage, 100 * track->detectionRate);
    if (track->coverage == 0.0)
        return fail(o.video + ": no face found in any frame");

    FlameSequence seq;
    seq.motion = track->motion;
    Json prov;
    prov["generator"] = "listener-cli track";
    prov["command"] = invocation();
    prov["tracking"] = track->summary();
    seq.provenanceJson = prov.dump();
    if (Status s = writeFlameJson(o.out, seq); !s.ok())
        return fail(s.error().message);
    std::printf("  wrote %s\n", o.out.c_str());
    if (!o.debugVideo.empty()) {
        if (Status s = writeDebugVideo(o.debugVideo, *track, (*tracker)->fitter(), progress);
            !s.ok())
            return fail(s.error().message);
        std::printf("  wrote %s\n", o.debugVideo.c_str());
    }
    return 0;
}

}  // namespace

void addTrackCommand(CLI::App& app, int& exitCode) {
    auto o = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand(
        "track",
        "Track the speaker's face in a video (dlib landmarks fitted with a face model) and write "
        "its motion as FLAME sequence JSON; see docs/tracking.md");
    cmd->add_option("--video", o->video, "Speaker video (any format FFmpeg reads)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("-o,--out", o->out, "Output motion (.json)")->required();
    cmd->add_option("--face", o->face, "Face model: 'proxy' (built in) or a FLAME .npz")
        ->capture_default_str();
    cmd->add_option("--debug-video", o->debugVideo,
                    "Also write an MP4 with the landmarks and the fitted mesh outline drawn on");
    cmd->add_option("--focal", o->focal,
                    "Camera focal length in pixels (default: a 50 degree field of view)");
    cmd->add_option("--redetect", o->redetect, "Run the whole-frame detector every N frames")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
    cmd->add_flag("--no-smoothing", o->noSmoothing, "Fit the raw landmarks of each frame");
    cmd->callback([o, &exitCode]() { exitCode = runTrack(*o); });
}

}  // namespace ls::cli
