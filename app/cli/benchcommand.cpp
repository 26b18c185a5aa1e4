#include <cstdio>
#include <memory>
#include <optional>

#include "app/cli/commands.h"
#include "core/audio/melspectrogram.h"
#include "core/base/json.h"
#include "core/base/memorytuning.h"
#include "core/model/benchmark.h"
#include "core/model/modelbundle.h"
#include "core/synth/conversation.h"
#include "core/synth/synthconfig.h"

namespace ls::cli {

namespace {

// The authors' PyTorch code on this 2-core machine (python3-torch 1.13, 2 threads, reference
// config, batch 1; training at batch 32). See docs/model.md.
constexpr double kRefVqEncodeMs = 5.5, kRefVqDecodeMs = 7.8, kRefPredictorMs = 6.1,
                 kRefStepMs = 21.0;
constexpr double kRef60sSeconds = 4.7, kRefVqTrain = 65.0, kRefPredictorTrain = 86.0;

void print(const ModelBenchmark& b, bool reference) {
    std::printf("\n== config %s (VQ-VAE %.2f M, predictor %.2f M parameters), %d threads ==\n",
                b.config.c_str(), b.vqParamsMillions, b.predictorParamsMillions, b.threads);
    auto row = [&](const char* what, double value, const char* unit, double anchor,
                   bool lowerIsBetter) {
        std::printf("  %-42s %9.2f %-6s", what, value, unit);
        if (reference && anchor > 0)
            std::printf("  (reference code %.2f: %.2fx %s)", anchor,
                        lowerIsBetter ? anchor / value : value / anchor, "faster");
        std::printf("\n");
    };
    row("VQ encode, 32 frames, batch 1", b.vqEncode32Ms, "ms", kRefVqEncodeMs, true);
    row("VQ decode, 32 frames, batch 1", b.vqDecode32Ms, "ms", kRefVqDecodeMs, true);
    row("  the same as generation runs it, 1 thread", b.vqDecodeSpanMs, "ms", kRefVqDecodeMs, true);
    row("predictor forward, batch 1", b.predictorForwardMs, "ms", kRefPredictorMs, true);
    row("decode + re-encode + predict step", b.fullStepMs, "ms", kRefStepMs, true);
    std::printf("  generation and resampling with model: %s\n", b.generationModel.c_str());
    row("generate 60 s of listener motion", b.generate60sSeconds, "s", kRef60sSeconds, true);
    row("  the same, first run in the process", b.generate60sColdSeconds, "s", kRef60sSeconds,
        true);
    row("  speaker side, whole clip, batched", b.speakerEncodeMs, "ms", 0, true);
    row("  predictor step, per window", b.stepMsPerWindow, "ms", 0, true);
    std::printf("  %-42s %9.2f %-6s  (%d spans, %.2f ms each; %d windows)\n",
                "  decoding, all spans batched", b.decodeMs, "ms", b.spans, b.decodeMsPerSpan,
                b.windows);
    row("resample one window + redecode, p50", b.resampleP50Ms, "ms", 0, true);
    row("resample one window + redecode, p95", b.resampleP95Ms, "ms", 0, true);
    std::printf("  %-42s %9.1f steps, %.1f spans decoded\n", "  per resample, mean",
                b.resampleStepsMean, b.resampleSpansMean);
    if (!b.clipLabel.empty()) {
        std::printf("  on %s:\n", b.clipLabel.c_str());
        row("  resample one window + redecode, p50", b.clipResampleP50Ms, "ms", 0, true);
        row("  resample one window + redecode, p95", b.clipResampleP95Ms, "ms", 0, true);
        std::printf("  %-42s %9.1f steps, %.1f spans decoded\n", "    per resample, mean",
                    b.clipResampleStepsMean, b.clipResampleSpansMean);
        std::printf("  %-42s %9.2f ms: steps %.2f, decoding %.2f, cross-fading %.2f, rest %.2f\n",
                    "    time per resample, mean", b.clipResampleMeanMs, b.clipResampleStepMs,
                    b.clipResampleDecodeMs, b.clipResampleAssembleMs,
                    b.clipResampleMeanMs - b.clipResampleStepMs - b.clipResampleDecodeMs -
                        b.clipResampleAssembleMs);
    }
    row("resample, next windows pinned, p50", b.resampleBoundedP50Ms, "ms", 0, true);
    row("resample, next windows pinned, p95", b.resampleBoundedP95Ms, "ms", 0, true);
    row("VQ-VAE training, batch 32", b.vqTrainSequencesPerSecond, "seq/s", kRefVqTrain, false);
    std::printf("  %-42s %9.1f / %.1f / %.1f ms\n", "  forward / backward / optimiser step",
                b.vqTrainForwardMs, b.vqTrainBackwardMs, b.vqTrainOptimizerMs);
    row("predictor training, batch 32", b.predictorTrainSequencesPerSecond, "seq/s",
        kRefPredictorTrain, false);
    row("float32 matrix product, 2048^3 (libtorch)", b.gemmGflops, "GFLOP/s", 0, false);
    row("  the same, the model's (oneDNN)", b.denseGflops, "GFLOP/s", 0, false);
    row("peak RSS so far", b.peakRssMiB, "MiB", 0, true);
}

// The first key of the model's own sections (vq, predictor) in which the two configs differ, as
// "vq.codebook_size: 128 in the config, 256 in the bundle"; empty when they describe the same model
// (training and sampling settings may differ).
std::string architectureDifference(const ModelConfig& config, const ModelConfig& bundle) {
    const Json mine = config.toJson(), theirs = bundle.toJson();
    for (const char* section : {"vq", "predictor"})
        for (const auto& [key, value] : mine[section].items())
            if (const Json other = theirs[section].value(key, Json()); other != value)
                return std::string(section) + "." + key + ": " + value.dump() + " in the config, " +
                       other.dump() + " in the bundle";
    return {};
}

// A 3-minute synthetic conversation's speaker side (the default synth config, seed 1) for the
// bundle's audio features: what resampling meets on speech rather than on noise.
BenchClip syntheticClip(const ModelBundle& bundle) {
    SynthConfig config;
    config.conversationSeconds = 180;
    const Conversation c = generateConversation(config, 1);
    BenchClip clip;
    clip.label = "speech: a synthetic conversation (synth seed 1, 180 s)";
    clip.mel =
        MelSpectrogram(bundle.config().audio).computeForMotion(c.speakerAudio, c.speaker.frames());
    clip.speaker = c.speaker;
    return clip;
}

}  // namespace

void addBenchCommand(CLI::App& app, int& exitCode) {
    struct Options {
        // The shipped model's recipe beside the two built-in configs (paths from the repo root).
        std::vector<std::string> configs{"reference", "studio",
                                         "models/configs/listening-concat.json"};
        std::vector<std::string> models{"models/configs/listening-concat.json=models/studio.lsm"};
        int threads = 2;
        bool quick = false;
        bool cpuTime = false;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand("bench",
                                       "Measure generation, editing and training speed for the "
                                       "model configs (run on an idle machine)");
    cmd->add_option("-c,--config", o->configs, "Configs to measure")->capture_default_str();
    cmd->add_option("--threads", o->threads, "Torch threads")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    cmd->add_option(
           "--model", o->models,
           "<config>=<bundle>: a trained bundle for the generation/resample figures of that config")
        ->capture_default_str();
    cmd->add_flag("--quick", o->quick, "Short loops (rough figures; for smoke tests)");
    cmd->add_flag(
        "--cpu-time", o->cpuTime,
        "Time with process CPU time, not the wall clock (a busy machine; use --threads 1)");
    cmd->callback([o, &exitCode]() {
        std::printf("malloc: %s (core/base/memorytuning.h)\n",
                    tuneAllocator() ? "keeps freed memory for reuse" : "glibc defaults");
        for (const std::string& name : o->configs) {
            auto config = ModelConfig::load(name);
            if (!config.ok()) {
                std::fprintf(stderr, "listener-cli bench: %s\n", config.error().message.c_str());
                exitCode = 2;
                return;
            }
            std::shared_ptr<const ModelBundle> trained;
            for (const std::string& m : o->models) {
                const size_t eq = m.find('=');
                if (eq == std::string::npos || m.substr(0, eq) != name)
                    continue;
                auto loaded = ModelBundle::load(m.substr(eq + 1));
                if (!loaded.ok()) {
                    std::fprintf(stderr, "listener-cli bench: %s (using an untrained model)\n",
                                 loaded.error().message.c_str());
                    continue;
                }
                // The figures pair the config's training with the bundle's generation: the two
                // must be the same model.
                const std::string differs = architectureDifference(*config, (*loaded)->config());
                if (!differs.empty()) {
                    std::fprintf(stderr,
                                 "listener-cli bench: %s was trained with config '%s', whose "
                                 "model is not that of '%s' (%s)\n",
                                 m.substr(eq + 1).c_str(), (*loaded)->config().name.c_str(),
                                 name.c_str(), differs.c_str());
                    exitCode = 2;
                    return;
                }
                trained = *loaded;
            }
            if (o->cpuTime)
                std::printf("\n(timings are process CPU time)\n");
            std::optional<BenchClip> clip;
            if (trained)
                clip = syntheticClip(*trained);
            print(runModelBenchmark(*config, o->threads, o->quick, trained, o->cpuTime,
                                    clip ? &*clip : nullptr),
                  true);
        }
    });
}

}  // namespace ls::cli
