#include <cstdio>
#include <memory>

#include "app/cli/cliprogress.h"
#include "app/cli/commands.h"
#include "core/model/trainer.h"

namespace ls::cli {

namespace {

struct TrainCliOptions {
    std::string data, config = "studio", out, resume, vqFrom;
    int maxSteps = -1, threads = -1;
    double maxMinutes = -1;
    uint64_t seed = 0;
    bool seedGiven = false;
    std::string command;
};

int runTrain(const TrainCliOptions& o) {
    auto config = ModelConfig::load(o.config);
    if (!config.ok()) {
        std::fprintf(stderr, "listener-cli train: %s\n", config.error().message.c_str());
        return 2;
    }
    TrainOptions options;
    options.dataDir = o.data;
    options.config = *config;
    if (o.threads > 0)
        options.config.train.threads = o.threads;
    if (o.seedGiven)
        options.config.train.seed = o.seed;
    options.outPath = o.out;
    options.resumePath = o.resume;
    options.vqFromPath = o.vqFrom;
    options.maxSteps = o.maxSteps;
    options.maxMinutes = o.maxMinutes;
    options.command = o.command;
    std::fprintf(stderr, "training config '%s' on %s with %d threads -> %s\n",
                 options.config.name.c_str(), o.data.c_str(), options.config.train.threads,
                 o.out.c_str());
    // Progress lines come from the reports; CliProgress only supplies Ctrl-C cancellation.
    class Quiet final : public Progress {
    public:
        void update(int64_t, int64_t, std::string_view) override {}
        bool isCancelled() const override { return m_inner.isCancelled(); }
        CliProgress m_inner;
    } progress;
    auto summary = trainModel(options, progress, [](const TrainReport& r) {
        std::fprintf(stderr, "%-9s step %5d/%d  loss %.4f", r.stage.c_str(), r.step, r.totalSteps,
                     r.loss);
        if (r.validationLoss >= 0)
            std::fprintf(stderr, "  val %.4f", r.validationLoss);
        std::fprintf(stderr, "  %.1f steps/s (%.0f seq/s)  eta %.0fs%s\n", r.stepsPerSecond,
                     r.sequencesPerSecond, r.etaSeconds, r.checkpointSaved ? "  [checkpoint]" : "");
    });
    if (!summary.ok()) {
        std::fprintf(stderr, "listener-cli train: %s\n", summary.error().message.c_str());
        return 1;
    }
    if (summary->interrupted) {
        std::fprintf(stderr,
                     "interrupted: checkpoint saved to %s.ckpt; continue with --resume %s.ckpt\n",
                     o.out.c_str(), o.out.c_str());
        return 130;
    }
    std::printf(
        "trained %s: vq %d steps (val L1 %.4f, %d codes used), predictor %d steps (val loss %.4f, "
        "accuracy %.3f), %.1f s\n",
        o.out.c_str(), summary->vqSteps, summary->vqValidationLoss, summary->codesUsed,
        summary->predictorSteps, summary->predictorValidationLoss,
        summary->predictorValidationAccuracy, summary->wallSeconds);
    return 0;
}

}  // namespace

void addTrainCommand(CLI::App& app, int& exitCode) {
    auto o = std::make_shared<TrainCliOptions>();
    CLI::App* cmd = app.add_subcommand(
        "train",
        "Train a listener model: stage 1 the motion VQ-VAE, stage 2 the predictor (VQ frozen); "
        "writes one model bundle");
    cmd->add_option("-d,--data", o->data, "L2L dataset folder (e.g. from listener-cli synth)")
        ->required()
        ->check(CLI::ExistingDirectory);
    cmd->add_option("-c,--config", o->config, "studio | reference | a config JSON (docs/model.md)")
        ->capture_default_str();
    cmd->add_option("-o,--out", o->out, "Bundle to write (checkpoints go to <out>.ckpt)")
        ->required();
    cmd->add_option("--resume", o->resume, "Continue from a checkpoint or bundle")
        ->check(CLI::ExistingFile);
    cmd->add_option("--vq-from", o->vqFrom,
                    "Reuse this finished bundle's VQ-VAE (same vq config) and train only the "
                    "predictor: for ablations that differ only in the predictor")
        ->check(CLI::ExistingFile)
        ->excludes("--resume");
    cmd->add_option("--max-steps", o->maxSteps, "Cap the steps of each stage")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--max-minutes", o->maxMinutes, "Wall-clock budget for the run")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--threads", o->threads, "Torch threads (default: the config's, 2)")
        ->check(CLI::PositiveNumber);
    CLI::Option* seed =
        cmd->add_option("--seed", o->seed, "Seed for initialisation, split and batches");
    cmd->callback([o, seed, &exitCode]() {
        o->seedGiven = seed->count() > 0;
        o->command = invocation();
        exitCode = runTrain(*o);
    });
}

}  // namespace ls::cli
