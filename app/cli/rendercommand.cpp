// listener-cli render: poses a motion file with a face model, renders every frame offscreen
// (core/render) and writes an H.264 MP4 (core/media), optionally side by side with the
// speaker video and with audio.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "app/cli/cliprogress.h"
#include "app/cli/commands.h"
#include "core/face/proxyhead.h"
#include "core/media/imageops.h"
#include "core/media/mediainfo.h"
#include "core/media/videoreader.h"
#include "core/media/videowriter.h"
#include "core/motion/flamejson.h"
#include "core/render/facerenderer.h"
#if __has_include("core/face/flamemodel.h")
#include "core/face/flamemodel.h"
#define LS_RENDER_HAVE_FLAME 1
#endif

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

Result<std::unique_ptr<FaceModel>> loadFace(const std::string& face) {
    if (face == "proxy")
        return std::unique_ptr<FaceModel>(std::make_unique<ProxyHead>());
#ifdef LS_RENDER_HAVE_FLAME
    LS_ASSIGN_OR_RETURN(auto flame, FlameModel::load(face));
    return std::unique_ptr<FaceModel>(std::move(flame));
#else
    if (!fs::exists(face)) {
        return makeError(ErrorCode::Io,
                         face + ": no such face file (use --face proxy or a FLAME .npz)");
    }
    return makeError(ErrorCode::Unsupported,
                     face +
                         ": FLAME .npz faces are not supported by this build yet; use "
                         "--face proxy");
#endif
}

// Motion frame at output time `seconds`: linear interpolation between the two nearest
// frames (the parameters are small rotations and blendshape weights), clamped at the ends.
void sampleMotion(const MotionSequence& motion, double seconds, std::vector<float>& out) {
    out.resize(kMotionDims);
    const double p = std::clamp(seconds * motion.fps(), 0.0, double(motion.frames() - 1));
    const int a = int(std::floor(p));
    const int b = std::min(a + 1, motion.frames() - 1);
    const float w = float(p - a);
    for (int k = 0; k < kMotionDims; ++k)
        out[size_t(k)] = (1.0f - w) * motion.data()(a, k) + w * motion.data()(b, k);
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
    auto face = loadFace(o.face);
    if (!face.ok())
        return fail(face.error().message);

    const double fps = o.fps > 0 ? o.fps : motion->fps();
    const int frames = std::max(1, int(std::lround(motion->durationSeconds() * fps)));

    RenderSettings renderSettings;
    renderSettings.width = width;
    renderSettings.height = height;
    auto renderer = FaceRenderer::create(**face, renderSettings);
    if (!renderer.ok())
        return fail(renderer.error().message);

    std::optional<VideoReader> speaker;
    SideBySideLayout layout;
    int outWidth = width, outHeight = height;
    if (!o.speakerVideo.empty()) {
        auto reader = VideoReader::open(o.speakerVideo);
        if (!reader.ok())
            return fail(reader.error().message);
        speaker.emplace(std::move(*reader));
        layout = sideBySideLayout(speaker->width(), speaker->height(), width, height);
        outWidth = layout.width;
        outHeight = layout.height;
    }

    VideoWriterSettings writerSettings;
    writerSettings.width = outWidth;
    writerSettings.height = outHeight;
    writerSettings.fps = fps;
    writerSettings.crf = o.crf;
    writerSettings.preset = o.preset;
    if (!o.noAudio) {
        if (!o.audio.empty()) {
            writerSettings.audioPath = o.audio;
        } else if (speaker) {
            auto info = probeMedia(o.speakerVideo);
            if (info.ok() && info->hasAudio)
                writerSettings.audioPath = o.speakerVideo;
        }
    }
    if (const fs::path parent = fs::path(o.out).parent_path(); !parent.empty()) {
        std::error_code ec;
        fs::create_directories(parent, ec);
        if (ec)
            return fail(parent.string() + ": cannot create folder (" + ec.message() + ")");
    }
    // Ctrl-C: CliProgress turns SIGINT into a flag; the writer's partial file is removed when
    // it is destroyed unfinished, so the output path never holds a half file.
    CliProgress progress;
    auto writer = VideoWriter::open(o.out, writerSettings);
    if (!writer.ok())
        return fail(writer.error().message);

    std::fprintf(
        stderr, "render: %d frames at %g fps, %dx%d%s%s\n", frames, fps, writer->encodedWidth(),
        writer->encodedHeight(), speaker ? " (speaker | listener)" : "",
        writerSettings.audioPath.empty()
            ? ""
            : (", audio from " + fs::path(writerSettings.audioPath).filename().string()).c_str());
    const auto start = std::chrono::steady_clock::now();
    auto lastPrint = start;
    std::vector<float> frame;
    std::optional<VideoFrame> speakerFrame;
    int64_t speakerIndex = -1;
    for (int t = 0; t < frames; ++t) {
        if (progress.isCancelled()) {
            std::fprintf(stderr,
                         "listener-cli render: cancelled after %d of %d frames; %s was "
                         "not written\n",
                         t, frames, o.out.c_str());
            return 130;
        }
        const double seconds = double(t) / fps;
        sampleMotion(*motion, seconds, frame);
        auto image = (*renderer)->renderFrame(frame.data());
        if (!image.ok())
            return fail(image.error().message);
        if (speaker) {
            // The speaker frame on screen at this time; past the video's end its last frame
            // stays. Sequential targets decode forward without seeking.
            const int64_t want = int64_t(std::floor(seconds * speaker->fps() + 1e-6));
            if (want != speakerIndex) {
                auto next = speaker->frameAtTime(seconds);
                if (next.ok()) {
                    speakerFrame = std::move(*next);
                } else if (next.error().code != ErrorCode::NotFound) {
                    return fail(next.error().message);
                }
                speakerIndex = want;
            }
            auto composed =
                composeSideBySide(speakerFrame ? &*speakerFrame : nullptr, *image, layout);
            if (!composed.ok())
                return fail(o.out + ": " + composed.error().message);
            if (auto s = writer->write(*composed); !s.ok())
                return fail(s.error().message);
        } else if (auto s = writer->write(*image); !s.ok()) {
            return fail(s.error().message);
        }
        const auto now = std::chrono::steady_clock::now();
        if (now - lastPrint > std::chrono::milliseconds(500) || t + 1 == frames) {
            lastPrint = now;
            const double elapsed = std::chrono::duration<double>(now - start).count();
            const double rate = elapsed > 0 ? (t + 1) / elapsed : 0.0;
            std::fprintf(stderr, "render %d/%d frames (%3.0f%%) %.1f frames/s eta %.1fs\n", t + 1,
                         frames, 100.0 * (t + 1) / frames, rate,
                         rate > 0 ? (frames - t - 1) / rate : 0.0);
        }
    }
    if (auto s = writer->finish(); !s.ok())
        return fail(s.error().message);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("wrote %s (%d frames, %dx%d, %g fps, %s%s) in %.1f s: %.1f frames/s\n",
                o.out.c_str(), frames, writer->encodedWidth(), writer->encodedHeight(), fps,
                secondsText(frames / fps).c_str(), writer->hasAudio() ? ", with audio" : "",
                elapsed, elapsed > 0 ? frames / elapsed : 0.0);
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
