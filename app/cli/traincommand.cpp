#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "app/cli/cliprogress.h"
#include "app/cli/commands.h"
#include "app/cli/launcher.h"
#include "core/base/fileio.h"
#include "core/base/json.h"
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
    ParallelOptions parallel;  // local ranks, or this process' place in a job across machines
    std::string stepLog, reportJson;
};

Json summaryJson(const TrainSummary& s) {
    return {{"world_size", s.worldSize},
            {"batch", s.batchSize},
            {"wall_seconds", s.wallSeconds},
            {"vq",
             {{"steps", s.vqStepsRun},
              {"step_seconds", s.vqStepSeconds},
              {"communication_seconds", s.vqCommunicationSeconds},
              {"bytes_per_step", s.vqBytesPerStep},
              {"exchanges", s.vqExchanges}}},
            {"predictor",
             {{"steps", s.predictorStepsRun},
              {"step_seconds", s.predictorStepSeconds},
              {"communication_seconds", s.predictorCommunicationSeconds},
              {"bytes_per_step", s.predictorBytesPerStep},
              {"exchanges", s.predictorExchanges}}}};
}

// --nproc N: N local ranks of this same command.
int runLocalTrain(const TrainCliOptions& o, const ModelConfig& config) {
    const int nproc = o.parallel.nproc;
    if (config.train.batchSize % nproc != 0) {
        std::fprintf(stderr,
                     "listener-cli train: the batch of %d sequences does not divide among %d "
                     "ranks; choose a --nproc that divides it\n",
                     config.train.batchSize, nproc);
        return 2;
    }
    LocalJob job;
    job.ranks = nproc;
    job.threadsPerRank = o.threads > 0 ? o.threads : std::max(1, config.train.threads / nproc);
    job.timeoutSeconds = o.parallel.timeout;
    job.bindCpus = o.parallel.bindCpus;
    job.arguments = withoutOptions(arguments(), {"--nproc", "--threads", "--timeout"});
    job.command = o.command;
    std::fprintf(stderr, "training config '%s' on %s with %d local ranks x %d threads -> %s\n",
                 config.name.c_str(), o.data.c_str(), nproc, job.threadsPerRank, o.out.c_str());
    return runLocalJob(job, "train");
}

int runTrain(const TrainCliOptions& o) {
    auto config = ModelConfig::load(o.config);
    if (!config.ok()) {
        std::fprintf(stderr, "listener-cli train: %s\n", config.error().message.c_str());
        return 2;
    }
    if (o.parallel.nproc > 1)
        return runLocalTrain(o, *config);
    TrainOptions options;
    if (std::string error; !worldFromOptions(o.parallel, options.world, error)) {
        std::fprintf(stderr, "listener-cli train: %s\n", error.c_str());
        return 2;
    }
    const int rank = options.world.rank;
    const std::string who =
        options.world.size > 1 ? " (rank " + std::to_string(rank) + ")" : std::string();
    options.stepLogPath = o.stepLog;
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
    if (rank == 0 && options.world.size == 1)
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
        std::fprintf(stderr, "listener-cli train%s: %s\n", who.c_str(),
                     summary.error().message.c_str());
        return exitStatusFor(summary.error());
    }
    if (rank != 0)
        return summary->interrupted ? 130 : 0;
    if (!o.reportJson.empty()) {
        const Status written = writeFileAtomic(o.reportJson, summaryJson(*summary).dump(2) + "\n");
        if (!written.ok()) {
            std::fprintf(stderr, "listener-cli train: %s\n", written.error().message.c_str());
            return 1;
        }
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
    if (summary->worldSize > 1) {
        const double steps = summary->vqStepSeconds + summary->predictorStepSeconds;
        const double talk =
            summary->vqCommunicationSeconds + summary->predictorCommunicationSeconds;
        std::printf(
            "%d ranks: %.2f MB (vq) and %.2f MB (predictor) all-reduced per step and "
            "rank; %.0f%% of the step time in communication\n",
            summary->worldSize, summary->vqBytesPerStep / 1e6, summary->predictorBytesPerStep / 1e6,
            steps > 0 ? 100 * talk / steps : 0.0);
    }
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
    addParallelOptions(cmd, o->parallel,
                       "the batch (each with --threads threads; default: the "
                       "config's threads / N)");
    cmd->add_option("--step-log", o->stepLog,
                    "Diagnostics: append each step's loss and parameter hash to <path>.rank<R>")
        ->group("Diagnostics");
    cmd->add_option("--report-json", o->reportJson,
                    "Write the run's step throughput and communication figures as JSON")
        ->group("Diagnostics");
    cmd->callback([o, seed, &exitCode]() {
        o->seedGiven = seed->count() > 0;
        // A rank of a local job records the command the user typed, not its own.
        const char* job = std::getenv("LS_JOB_COMMAND");
        o->command = job && *job ? std::string(job) : invocation();
        exitCode = runTrain(*o);
    });
}

}  // namespace ls::cli
