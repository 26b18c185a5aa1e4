// listener-cli render: poses a motion file with a face model, renders every frame offscreen
// (core/render) and writes an H.264 MP4 (core/media), optionally side by side with the
// speaker video and with audio.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/cli/cliprogress.h"
#include "app/cli/commands.h"
#include "app/cli/faceoption.h"
#include "core/media/mediainfo.h"
#include "core/motion/flamejson.h"
#include "core/render/performancevideo.h"

namespace fs = std::filesystem;

namespace ls::cli {

namespace {

struct RenderOptions {
    std::string motion, face = "proxy", speakerVideo, audio, size = "512x512", out;
    std::string preset = "veryfast";
    double fps = 0;
    int crf = 20;
    bool noAudio = false;
};

int fail(const std::string& message) {
    std::fprintf(stderr, "listener-cli render: %s\n", message.c_str());
    return 1;
}

std::string secondsText(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f s", s);
    return buf;
}

int runRender(const RenderOptions& o) {
    int width = 0, height = 0;
    char tail = 0;
    if (std::sscanf(o.size.c_str(), "%dx%d%c", &width, &height, &tail) != 2 || width < 16 ||
        height < 16 || width > 4096 || height > 4096) {
        std::fprintf(stderr,
                     "listener-cli render: --size: expected WxH with 16..4096 each, found '%s'\n",
                     o.size.c_str());
        return 2;
    }
    auto motion = readMotionFile(o.motion);
    if (!motion.ok())
        return fail(motion.error().message);
    if (motion->empty())
        return fail(o.motion + ": no motion frames");
    if (auto finite = motion->checkFinite(o.motion); !finite.ok())
        return fail(finite.error().message);
    auto face = loadFaceOption(o.face);
    if (!face.ok())
        return fail(face.error().message);

    PerformanceVideoSettings settings;
    settings.width = width;
    settings.height = height;
    settings.fps = o.fps;
    settings.crf = o.crf;
    settings.preset = o.preset;
    settings.speakerVideo = o.speakerVideo;
    if (!o.noAudio) {
        if (!o.audio.empty()) {
            settings.audioPath = o.audio;
        } else if (!o.speakerVideo.empty()) {
            auto info = probeMedia(o.speakerVideo);
            if (info.ok() && info->hasAudio)
                settings.audioPath = o.speakerVideo;
        }
    }
    if (const fs::path parent = fs::path(o.out).parent_path(); !parent.empty()) {
        std::error_code ec;
        fs::create_directories(parent, ec);
        if (ec)
            return fail(parent.string() + ": cannot create folder (" + ec.message() + ")");
    }
    const double fps = o.fps > 0 ? o.fps : motion->fps();
    std::fprintf(
        stderr, "render: %d frames at %g fps%s%s\n",
        std::max(1, int(std::lround(motion->durationSeconds() * fps))), fps,
        o.speakerVideo.empty() ? "" : " (speaker | listener)",
        settings.audioPath.empty()
            ? ""
            : (", audio from " + fs::path(settings.audioPath).filename().string()).c_str());
    // Ctrl-C: CliProgress turns SIGINT into cancellation; no file is left at --out. Progress
    // lines carry the render speed.
    class RenderProgress final : public Progress {
    public:
        void update(int64_t done, int64_t total, std::string_view) override {
            const auto now = std::chrono::steady_clock::now();
            if (now - m_lastPrint < std::chrono::milliseconds(500) && done != total)
                return;
            m_lastPrint = now;
            const double elapsed = std::chrono::duration<double>(now - m_start).count();
            const double rate = elapsed > 0 ? double(done) / elapsed : 0.0;
            std::fprintf(stderr, "render %lld/%lld frames (%3.0f%%) %.1f frames/s eta %.1fs\n",
                         static_cast<long long>(done), static_cast<long long>(total),
                         total > 0 ? 100.0 * double(done) / double(total) : 0.0, rate,
                         rate > 0 ? double(total - done) / rate : 0.0);
        }
        bool isCancelled() const override { return m_cancel.isCancelled(); }

    private:
        CliProgress m_cancel;
        std::chrono::steady_clock::time_point m_start = std::chrono::steady_clock::now();
        std::chrono::steady_clock::time_point m_lastPrint{};
    } progress;
    auto summary = renderPerformanceVideo(**face, *motion, settings, o.out, progress);
    if (!summary.ok()) {
        if (summary.error().code == ErrorCode::Cancelled) {
            std::fprintf(stderr, "listener-cli render: %s; %s was not written\n",
                         summary.error().message.c_str(), o.out.c_str());
            return 130;
        }
        return fail(summary.error().message);
    }
    std::printf("wrote %s (%d frames, %dx%d, %g fps, %s%s) in %.1f s: %.1f frames/s\n",
                o.out.c_str(), summary->frames, summary->width, summary->height, summary->fps,
                secondsText(summary->frames / summary->fps).c_str(),
                summary->hasAudio ? ", with audio" : "", summary->seconds,
                summary->seconds > 0 ? summary->frames / summary->seconds : 0.0);
    return 0;
}

}  // namespace

void addRenderCommand(CLI::App& app, int& exitCode) {
    auto o = std::make_shared<RenderOptions>();
    CLI::App* cmd = app.add_subcommand(
        "render",
        "Render listener motion on a face to an H.264 MP4 (optionally beside the "
        "speaker video, with audio); needs an X display (Xvfb)");
    cmd->add_option("--motion", o->motion, "Listener motion: FLAME .json or .npy (frames x 56)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--face", o->face, "Face model: 'proxy' (built in) or a FLAME .npz")
        ->capture_default_str();
    cmd->add_option("--speaker-video", o->speakerVideo,
                    "Speaker video shown on the left, frame-synchronised; its audio is muxed "
                    "unless --audio is given")
        ->check(CLI::ExistingFile);
    cmd->add_option("--audio", o->audio,
                    "Audio to mux (any media file FFmpeg reads), trimmed "
                    "or padded to the video")
        ->check(CLI::ExistingFile);
    cmd->add_flag("--no-audio", o->noAudio, "Write no audio track");
    cmd->add_option("--size", o->size, "Listener render size WxH")->capture_default_str();
    cmd->add_option("--fps", o->fps, "Output frame rate (default: the motion's)")
        ->check(CLI::Range(1.0, 240.0));
    cmd->add_option("--crf", o->crf, "x264 quality, 0 (lossless) .. 51")
        ->check(CLI::Range(0, 51))
        ->capture_default_str();
    cmd->add_option("--preset", o->preset, "x264 speed preset (ultrafast .. veryslow)")
        ->capture_default_str();
    cmd->add_option("-o,--out", o->out, "Output video (.mp4; .mov and .mkv also work)")->required();
    cmd->callback([o, &exitCode]() { exitCode = runRender(*o); });
}

}  // namespace ls::cli
