#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/cli/cliprogress.h"
#include "app/cli/commands.h"
#include "core/audio/melspectrogram.h"
#include "core/base/rng.h"
#include "core/media/audiodecoder.h"
#include "core/model/codebook.h"
#include "core/model/generator.h"
#include "core/motion/flamejson.h"

namespace fs = std::filesystem;

namespace ls::cli {

namespace {

struct GenerateOptions {
    std::string model, audio, speakerMotion, out, reencode;
    int samples = 1;
    uint64_t seed = 1;
    double temperature = -1, topP = -1, guidance = -1;
};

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

int runGenerate(const GenerateOptions& o) {
    auto bundle = ModelBundle::load(o.model);
    if (!bundle.ok())
        return fail(bundle.error().message);
    if (!o.reencode.empty())
        return runReencode(o, *bundle);
    if (o.audio.empty())
        return fail("--audio is required (speaker audio to listen to)");
    if (o.guidance >= 0)
        if (auto s = (*bundle)->config().checkGuidance(o.guidance, o.model); !s.ok())
            return fail(s.error().message);
    CliProgress progress;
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
        if (auto s = generator->generate(progress); !s.ok())
            return fail(s.error().message);
        Json tokens = Json::array(), probabilities = Json::array();
        for (const TokenEntry& e : generator->tokens()) {
            tokens.push_back(e.code);
            probabilities.push_back(std::round(double(e.probability) * 1e4) / 1e4);
        }
        const SamplingParams params = generator->sampling(0);
        const Json provenance = {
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
            {"window_frames", kWindowFrames},
            {"tokens", tokens},
            {"probabilities", probabilities},
            {"pins", Json::array()}};
        const std::string path = takePath(o.out, take, o.samples);
        if (auto s = writeFlameJson(path, FlameSequence{generator->motion(), provenance.dump()});
            !s.ok())
            return fail(s.error().message);
        std::printf("wrote %s (%d frames, %d windows, take %d)\n", path.c_str(),
                    generator->frameCount(), generator->windowCount(), take);
    }
    return 0;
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
    cmd->add_option("-o,--out", o->out, "Output FLAME JSON; with --samples N, <stem>_take<i>.json")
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
    cmd->add_option("--reencode", o->reencode,
                    "Instead of generating: encode this listener motion (.npy or FLAME .json) to "
                    "the model's tokens and decode them (the VQ round trip)")
        ->check(CLI::ExistingFile);
    cmd->callback([o, &exitCode]() { exitCode = runGenerate(*o); });
}

}  // namespace ls::cli
