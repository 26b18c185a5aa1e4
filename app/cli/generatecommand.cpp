#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <thread>

#include "app/cli/cliprogress.h"
#include "app/cli/commands.h"
#include "app/cli/launcher.h"
#include "core/audio/melspectrogram.h"
#include "core/base/fileio.h"
#include "core/base/rng.h"
#include "core/inspect/codesteering.h"
#include "core/media/audiodecoder.h"
#include "core/model/codebook.h"
#include "core/model/generator.h"
#include "core/model/job.h"
#include "core/motion/flamejson.h"
#include "core/session/trackjson.h"

namespace fs = std::filesystem;

namespace ls::cli {

namespace {

struct GenerateOptions {
    std::string model, audio, speakerMotion, out, reencode, clips, steer, range;
    std::string clipEdges;  // "held" or "mean"; "": the model's
    int samples = 1;
    uint64_t seed = 1;
    double temperature = -1, topP = -1, guidance = -1;
    double faceTemperatureScale = -1, faceGuidanceScale = -1;  // < 0: the model's
    ParallelOptions parallel;
};

// One speaker clip of a batch: its audio and, where there is one, its motion.
struct Clip {
    std::string name, audio, motion;
};

bool isMedia(const fs::path& p) {
    static const std::vector<std::string> kinds = {".wav", ".mp3", ".flac", ".ogg", ".m4a",
                                                   ".mp4", ".mkv", ".webm", ".mov", ".opus"};
    std::string ext = p.extension().string();
    for (char& c : ext)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    return std::find(kinds.begin(), kinds.end(), ext) != kinds.end();
}

// The speaker motion beside an audio file or in a clip folder ("" when there is none).
std::string motionBeside(const fs::path& folder, const std::string& stem) {
    for (const std::string& name : {stem + ".json", stem + ".npy", stem + "_motion.npy"})
        if (fs::is_regular_file(folder / name))
            return (folder / name).string();
    return {};
}

// --clips: a folder (subfolders with speaker.wav, as synth's conversations, and media files with
// an optional <stem>.json / <stem>.npy speaker motion beside them) or a text file with one
// "audio [speaker-motion]" per line. Sorted by name, so every rank sees the same list.
Result<std::vector<Clip>> listClips(const std::string& path) {
    std::vector<Clip> clips;
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
        std::vector<fs::path> entries;
        for (const auto& e : fs::directory_iterator(path, ec))
            entries.push_back(e.path());
        std::sort(entries.begin(), entries.end());
        for (const fs::path& e : entries) {
            if (fs::is_directory(e) && fs::is_regular_file(e / "speaker.wav"))
                clips.push_back({e.filename().string(), (e / "speaker.wav").string(),
                                 motionBeside(e, "speaker")});
            else if (fs::is_regular_file(e) && isMedia(e))
                clips.push_back({e.stem().string(), e.string(),
                                 motionBeside(e.parent_path(), e.stem().string())});
        }
    } else {
        auto text = readFileText(path);
        if (!text.ok())
            return text.error();
        std::istringstream lines(*text);
        std::string line;
        const fs::path base = fs::path(path).parent_path();
        for (int n = 1; std::getline(lines, line); ++n) {
            std::istringstream words(line);
            std::string audio, motion;
            if (!(words >> audio) || audio[0] == '#')
                continue;
            words >> motion;
            auto resolve = [&](const std::string& p) {
                return p.empty() || fs::path(p).is_absolute() ? p : (base / p).string();
            };
            // Named by the audio's stem; synth's speaker.wav by its conversation folder.
            const fs::path a(resolve(audio));
            const std::string name = a.stem() == "speaker" && a.has_parent_path()
                                         ? a.parent_path().filename().string()
                                         : a.stem().string();
            Clip c{name, a.string(), resolve(motion)};
            if (!fs::is_regular_file(c.audio))
                return makeError(ErrorCode::NotFound, path + ":" + std::to_string(n) + ": " +
                                                          c.audio + ": no such file");
            clips.push_back(c);
        }
    }
    if (clips.empty())
        return makeError(ErrorCode::NotFound,
                         path +
                             ": no clips (folders with speaker.wav, media files, or a list "
                             "of \"audio [speaker-motion]\" lines)");
    for (size_t i = 1; i < clips.size(); ++i)
        for (size_t j = 0; j < i; ++j)
            if (clips[i].name == clips[j].name)
                return makeError(ErrorCode::InvalidArgument,
                                 path + ": two clips are named '" + clips[i].name + "' (" +
                                     clips[j].audio + ", " + clips[i].audio +
                                     "); their outputs would overwrite each other");
    return clips;
}

std::string takePath(const std::string& out, int take, int samples) {
    if (samples == 1)
        return out;
    const fs::path p(out);
    return (p.parent_path() /
            (p.stem().string() + "_take" + std::to_string(take) + p.extension().string()))
        .string();
}

int fail(const std::string& message) {
    std::fprintf(stderr, "listener-cli generate: %s\n", message.c_str());
    return 1;
}

// The VQ round trip of a listener motion through the generation decoder: what the codebook can
// express of a performance (the upper bound of any token sequence the predictor samples).
int runReencode(const GenerateOptions& o, const std::shared_ptr<const ModelBundle>& bundle) {
    auto motion = readMotionFile(o.reencode);
    if (!motion.ok())
        return fail(motion.error().message);
    auto codes = encodeMotion(*bundle, *motion);
    if (!codes.ok())
        return fail(o.reencode + ": " + codes.error().message);
    auto decoded = roundTripPerformance(bundle, *motion);
    if (!decoded.ok())
        return fail(o.reencode + ": " + decoded.error().message);
    Json tokens = Json::array();
    for (int c : *codes)
        tokens.push_back(c);
    const Json provenance = {{"generator", "listener-studio 0.1.0"},
                             {"model", bundle->id()},
                             {"reencoded", fs::path(o.reencode).filename().string()},
                             {"window_frames", kWindowFrames},
                             {"tokens", tokens},
                             {"pins", Json::array()}};
    if (auto s = writeFlameJson(o.out, FlameSequence{*decoded, provenance.dump()}); !s.ok())
        return fail(s.error().message);
    std::printf("wrote %s (%d frames re-encoded through %zu tokens)\n", o.out.c_str(),
                decoded->frames(), codes->size());
    return 0;
}

// The takes of one clip: o.audio (+ o.speakerMotion) to FLAME JSON at o.out (or its _take<i>).
int generateTakes(const GenerateOptions& o, const std::shared_ptr<const ModelBundle>& loaded,
                  CliProgress& progress) {
    const std::shared_ptr<const ModelBundle>* bundle = &loaded;
    auto audio =
        decodeAudio(o.audio, (*bundle)->config().audio.sampleRate, progress, kMaxClipSeconds);
    if (!audio.ok())
        return fail(audio.error().message);
    const int frames = int(std::lround(audio->durationSeconds() * kDefaultFps));
    if (frames < 1)
        return fail(o.audio + ": audio is shorter than one motion frame");
    const SpeakerInput input = (*bundle)->config().predictor.speakerInput;
    if (input != SpeakerInput::Audio && o.speakerMotion.empty())
        return fail(o.model + ": model " + (*bundle)->id() + " (speaker input '" +
                    speakerInputName(input) +
                    "') needs the speaker's motion: give --speaker-motion, or use an audio-only "
                    "model (models/studio-audio.lsm)");
    std::unique_ptr<MotionSequence> speaker;
    if (!o.speakerMotion.empty()) {
        auto m = readMotionTrack(o.speakerMotion, "speaker motion", frames);
        if (!m.ok())
            return fail(m.error().message);
        speaker = std::make_unique<MotionSequence>(std::move(*m));
    }
    if (const fs::path parent = fs::path(o.out).parent_path(); !parent.empty()) {
        std::error_code ec;
        fs::create_directories(parent, ec);
        if (ec)
            return fail(parent.string() + ": cannot create folder (" + ec.message() + ")");
    }
    // --steer over --range (seconds; the whole clip without it), as whole windows.
    std::array<double, kIntents> steer{};
    SteeringScores scores;
    const int windows = (frames + kWindowFrames - 1) / kWindowFrames;
    int steerBegin = 0, steerEnd = windows;
    if (!o.steer.empty()) {
        auto parsed = parseSteering(o.steer);
        if (!parsed.ok())
            return fail(parsed.error().message);
        steer = *parsed;
        auto computed = codeSteeringScores(**bundle);
        if (!computed.ok())
            return fail(o.model + ": " + computed.error().message);
        scores = std::move(*computed);
        if (!o.range.empty()) {
            double a = 0, b = 0;
            char tail = 0;
            if (std::sscanf(o.range.c_str(), "%lf:%lf%c", &a, &b, &tail) != 2 || !(a >= 0) ||
                !(b > a) || !std::isfinite(b))
                return fail(
                    "--range: expected START:END in seconds with END > START >= 0, "
                    "found '" +
                    o.range + "'");
            const double windowsPerSecond = kDefaultFps / kWindowFrames;
            steerBegin = int(std::min(std::floor(a * windowsPerSecond), double(windows)));
            steerEnd = int(std::min(std::ceil(b * windowsPerSecond), double(windows)));
            if (steerBegin >= steerEnd)
                return fail("--range " + o.range + " lies past the end of the clip (" +
                            std::to_string(frames / kDefaultFps) + " s)");
        }
    }
    const Eigen::MatrixXf mel =
        MelSpectrogram((*bundle)->config().audio).computeForMotion(*audio, frames);
    for (int take = 1; take <= o.samples; ++take) {
        const uint64_t projectSeed = mixSeed(o.seed, uint64_t(take));
        auto generator = Generator::create(*bundle, mel, speaker.get(), projectSeed, progress);
        if (!generator.ok())
            return fail(generator.error().message);
        if (o.temperature > 0 || o.topP > 0 || o.guidance >= 0) {
            SamplingParams params = generator->sampling(0);
            if (o.temperature > 0)
                params.temperature = o.temperature;
            if (o.topP > 0)
                params.topP = o.topP;
            if (o.guidance >= 0)
                params.guidance = o.guidance;
            generator->setSampling(0, generator->windowCount(), params);
        }
        if (!scores.empty()) {
            if (auto s = generator->setSteeringScores(scores); !s.ok())
                return fail(o.model + ": " + s.error().message);
            SamplingParams params = generator->sampling(steerBegin);
            params.steer = steer;
            generator->setSampling(steerBegin, steerEnd, params);
        }
        if (auto s = generator->generate(progress); !s.ok())
            return fail(s.error().message);
        Json tokens = Json::array(), probabilities = Json::array();
        for (const TokenEntry& e : generator->tokens()) {
            tokens.push_back(e.code);
            probabilities.push_back(std::round(double(e.probability) * 1e4) / 1e4);
        }
        const SamplingParams params = generator->sampling(0);
        Json provenance = {
            {"generator", "listener-studio 0.1.0"},
            {"model", (*bundle)->id()},
            {"model_file", fs::path(o.model).filename().string()},
            {"audio", fs::path(o.audio).filename().string()},
            {"speaker_motion",
             o.speakerMotion.empty() ? "" : fs::path(o.speakerMotion).filename().string()},
            {"seed", o.seed},
            {"take", take},
            {"project_seed", projectSeed},
            {"temperature", params.temperature},
            {"top_p", params.topP},
            {"guidance", params.guidance},
            {"clip_edges", clipEdgesName((*bundle)->config().clipEdges)},
            {"window_frames", kWindowFrames},
            {"tokens", tokens},
            {"probabilities", probabilities},
            {"pins", Json::array()}};
        std::vector<std::array<double, kIntents>> perWindow;
        for (int k = 0; k < generator->windowCount(); ++k)
            perWindow.push_back(generator->sampling(k).steer);
        if (Json st = steeringJson(perWindow); !st.is_null())
            provenance["steer"] = st;
        if (const Json face = (*bundle)->config().faceSamplingJson(); !face.is_null())
            provenance.update(face);
        const std::string path = takePath(o.out, take, o.samples);
        if (auto s = writeFlameJson(path, FlameSequence{generator->motion(), provenance.dump()});
            !s.ok())
            return fail(s.error().message);
        std::printf("wrote %s (%d frames, %d windows, take %d)\n", path.c_str(),
                    generator->frameCount(), generator->windowCount(), take);
    }
    return 0;
}

// --clips: every clip to <out>/<name>.json (or <name>_take<i>.json); with ranks, clip i goes to
// rank i mod N, each clip with the same seed as alone, so the files do not depend on the split.
// Rank 0 writes <out>/index.json once every rank has finished.
int runBatch(const GenerateOptions& o, const std::shared_ptr<const ModelBundle>& bundle,
             CliProgress& progress) {
    auto clips = listClips(o.clips);
    if (!clips.ok())
        return fail(clips.error().message);
    WorldOptions world;
    if (std::string error; !worldFromOptions(o.parallel, world, error))
        return fail(error);
    auto job = Job::join(world);
    if (!job.ok()) {
        fail(job.error().message);
        return exitStatusFor(job.error());  // the launcher retries a port in use
    }
    std::error_code ec;
    fs::create_directories(o.out, ec);
    if (ec)
        return fail(o.out + ": cannot create folder (" + ec.message() + ")");
    std::string failure;
    int done = 0;
    for (size_t i = 0; i < clips->size() && failure.empty(); ++i) {
        if (!(*job)->owns(i))
            continue;
        const Clip& c = (*clips)[i];
        GenerateOptions one = o;
        one.audio = c.audio;
        one.speakerMotion = c.motion.empty() ? o.speakerMotion : c.motion;
        one.out = (fs::path(o.out) / (c.name + ".json")).string();
        if (generateTakes(one, bundle, progress) != 0)
            failure = "clip " + c.name + " (" + c.audio + ") failed";
        else
            ++done;
        if (progress.isCancelled())
            failure = "cancelled";
    }
    const std::string me = failure.empty() ? "ok" : failure;
    auto reports = (*job)->allGather(me, "gathering the ranks' results");
    if (!reports.ok())
        return fail(reports.error().message);
    int failed = 0;
    for (size_t r = 0; r < reports->size(); ++r)
        if ((*reports)[r] != "ok") {
            ++failed;
            if ((*job)->rank() == 0)
                std::fprintf(stderr, "listener-cli generate: rank %zu: %s\n", r,
                             (*reports)[r].c_str());
        }
    if (failed > 0)
        return 1;
    if ((*job)->rank() != 0)
        return 0;
    Json index = Json::array();
    for (const Clip& c : *clips) {
        Json files = Json::array();
        const std::string out = (fs::path(o.out) / (c.name + ".json")).string();
        for (int take = 1; take <= o.samples; ++take)
            files.push_back(fs::path(takePath(out, take, o.samples)).filename().string());
        index.push_back({{"clip", c.name},
                         {"audio", fs::path(c.audio).filename().string()},
                         {"speaker_motion", fs::path(c.motion).filename().string()},
                         {"takes", files}});
    }
    const Json document = {{"format", "ls-generate-batch"},
                           {"model", bundle->id()},
                           {"seed", o.seed},
                           {"samples", o.samples},
                           {"clips", index}};
    const std::string indexPath = (fs::path(o.out) / "index.json").string();
    if (auto s = writeFileAtomic(indexPath, document.dump(2) + "\n"); !s.ok())
        return fail(s.error().message);
    std::printf("wrote %zu clips to %s (index.json lists them)\n", clips->size(), o.out.c_str());
    return 0;
}

int runGenerate(const GenerateOptions& o) {
    if (o.parallel.nproc > 1) {
        if (o.clips.empty())
            return fail("--nproc needs --clips (a folder or list of clips to share out)");
        LocalJob job;
        job.ranks = o.parallel.nproc;
        job.threadsPerRank =
            std::max(1, int(std::thread::hardware_concurrency()) / o.parallel.nproc);
        job.threadsOption = false;
        job.timeoutSeconds = o.parallel.timeout;
        job.bindCpus = o.parallel.bindCpus;
        job.arguments = withoutOptions(arguments(), {"--nproc", "--timeout"});
        return runLocalJob(job, "generate");
    }
    auto bundle = ModelBundle::load(o.model);
    if (!bundle.ok())
        return fail(bundle.error().message);
    if (auto edges = parseClipEdges(o.clipEdges, "--clip-edges"); edges.ok())
        (*bundle)->setClipEdges(*edges);
    if (auto s = (*bundle)->setFaceSampling(o.faceTemperatureScale, o.faceGuidanceScale, o.model);
        !s.ok())
        return fail(s.error().message);
    if (!o.reencode.empty())
        return runReencode(o, *bundle);
    if (o.audio.empty() && o.clips.empty())
        return fail("--audio is required (speaker audio to listen to), or --clips");
    if (o.guidance >= 0)
        if (auto s = (*bundle)->config().checkGuidance(o.guidance, o.model); !s.ok())
            return fail(s.error().message);
    CliProgress progress;
    if (!o.clips.empty())
        return runBatch(o, *bundle, progress);
    return generateTakes(o, *bundle, progress);
}

}  // namespace

void addGenerateCommand(CLI::App& app, int& exitCode) {
    auto o = std::make_shared<GenerateOptions>();
    CLI::App* cmd = app.add_subcommand(
        "generate", "Generate listener motion for a speaker clip as FLAME JSON takes");
    cmd->add_option("-m,--model", o->model, "Model bundle (models/*.lsm)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("-a,--audio", o->audio,
                    "Speaker audio: any media file FFmpeg reads (required unless --reencode)")
        ->check(CLI::ExistingFile);
    cmd->add_option("--speaker-motion", o->speakerMotion,
                    "Speaker motion (.npy frames x 56 or FLAME .json)")
        ->check(CLI::ExistingFile);
    cmd->add_option("-o,--out", o->out,
                    "Output FLAME JSON; with --samples N, <stem>_take<i>.json; with --clips, a "
                    "folder")
        ->required();
    cmd->add_option("-n,--samples", o->samples, "Number of takes")
        ->check(CLI::Range(1, 100))
        ->capture_default_str();
    cmd->add_option("-s,--seed", o->seed, "Seed; the same inputs and seed give identical files")
        ->capture_default_str();
    cmd->add_option("--temperature", o->temperature, "Sampling temperature (default: the model's)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--top-p", o->topP, "Nucleus top-p (default: the model's)")
        ->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--guidance", o->guidance,
                    "Classifier-free guidance scale (default: the model's; needs a model trained "
                    "with predictor.speaker_dropout)")
        ->check(CLI::Range(0.0, 10.0));
    cmd->add_option("--face-temperature-scale", o->faceTemperatureScale,
                    "Factored codes: the face codes' temperature as a multiple of the window's "
                    "(default: the model's sampling.face_temperature_scale)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--face-guidance-scale", o->faceGuidanceScale,
                    "Factored codes: the share of the guidance the face codes get, 0 (unguided) "
                    "to 4 (default: the model's sampling.face_guidance_scale)")
        ->check(CLI::Range(0.0, 4.0));
    cmd->add_option("--clip-edges", o->clipEdges,
                    "What the model sees beyond the clip's edges: held (a listener at rest, the "
                    "speaker's first and last frames) or mean (the training mean, no past: "
                    "sessions 1-22); default: the model's (docs/model.md, \"Clip edges\")")
        ->check(CLI::IsMember({"held", "mean"}));
    cmd->add_option("--reencode", o->reencode,
                    "Instead of generating: encode this listener motion (.npy or FLAME .json) to "
                    "the model's tokens and decode them (the VQ round trip)")
        ->check(CLI::ExistingFile);
    cmd->add_option("--clips", o->clips,
                    "Generate for many clips: a folder (subfolders with speaker.wav, as synth's "
                    "conversations, or media files with <stem>.json/.npy speaker motion beside "
                    "them) or a list file of \"audio [speaker-motion]\" lines; --out is then a "
                    "folder")
        ->check(CLI::ExistingPath)
        ->excludes("--audio")
        ->excludes("--reencode");
    cmd->add_option("--steer", o->steer,
                    "Steer by intent: intent=strength pairs, e.g. nod=+1.5,calm=1 (intents nod, "
                    "smile, brow, calm; strengths -3..3; docs/studio.md, \"Steering\")");
    cmd->add_option("--range", o->range,
                    "With --steer: the stretch START:END in seconds (whole windows; default the "
                    "whole clip)")
        ->needs("--steer");
    addParallelOptions(cmd, o->parallel, "the clips (with --clips)");
    cmd->callback([o, &exitCode]() { exitCode = runGenerate(*o); });
}

}  // namespace ls::cli
