#pragma once

#include <functional>
#include <string>

#include "core/base/progress.h"
#include "core/base/result.h"
#include "core/model/modelconfig.h"

namespace ls {

// This process' place in a data-parallel run (docs/model.md, "Distributed training"). Every
// rank passes the same options but its rank; rank 0 hosts the rendezvous at masterHost:
// masterPort and alone writes progress, checkpoints and the bundle. size 1: training alone.
struct WorldOptions {
    int rank = 0, size = 1;
    std::string masterHost = "127.0.0.1";
    int masterPort = 29500;
    // To join, and for any one collective operation, which includes the other ranks' waits
    // while rank 0 validates and checkpoints (a rank that dies is noticed at once).
    double timeoutSeconds = 300;
};

struct TrainOptions {
    std::string dataDir;  // an L2L channel folder (train/ is used; seeded train/val split)
    ModelConfig config;
    std::string outPath;     // the final bundle; checkpoints go to <outPath>.ckpt
    std::string resumePath;  // a checkpoint or bundle written by an earlier run (optional)
    // A finished bundle whose VQ-VAE (and listener normalisation) to reuse: stage 1 is skipped
    // and only the predictor trains. The VQ-VAE configs must match (Mismatch otherwise). Used
    // for the ablations, so variants differ only in their predictors.
    std::string vqFromPath;
    int maxSteps = -1;       // caps the steps of each stage (-1: the config's counts)
    double maxMinutes = -1;  // wall-clock budget for the whole run, split evenly between stages
    std::string command;     // recorded in provenance
    bool quiet = false;
    WorldOptions world;
    // Diagnostics: each rank appends "<stage> <step> <loss> <parameter hash>" per step to
    // <stepLogPath>.rank<R> (the tests compare ranks and runs with it).
    std::string stepLogPath;
};

// One line of training progress.
struct TrainReport {
    std::string stage;  // "vq" or "predictor"
    int step = 0, totalSteps = 0;
    double loss = 0;             // training loss (running mean since the last report)
    double validationLoss = -1;  // < 0: not evaluated at this step
    double stepsPerSecond = 0;
    double sequencesPerSecond = 0;
    double etaSeconds = 0;
    bool checkpointSaved = false;
};

struct TrainSummary {
    int vqSteps = 0, predictorSteps = 0;
    double vqValidationLoss = 0, predictorValidationLoss = 0;
    double predictorValidationAccuracy = 0;
    double wallSeconds = 0;
    int codesUsed = 0;  // distinct codes the VQ-VAE assigns to the validation set
    bool interrupted = false;
    // Throughput of the steps this run made (validation and checkpoints excluded), per stage:
    // seconds in steps, and of those, seconds waiting in collectives (data-parallel runs).
    int worldSize = 1;
    int batchSize = 0;  // the global batch
    int vqStepsRun = 0, predictorStepsRun = 0;
    double vqStepSeconds = 0, predictorStepSeconds = 0;
    double vqCommunicationSeconds = 0, predictorCommunicationSeconds = 0;
    int64_t vqBytesPerStep = 0, predictorBytesPerStep = 0;  // gradients all-reduced per rank
    // Collective operations in those steps (the gradient buckets, and each batch norm's
    // exchanges in the forward and backward passes).
    int64_t vqExchanges = 0, predictorExchanges = 0;
};

// Two-stage training: stage 1 the VQ-VAE on listener motion, stage 2 the predictor with the
// VQ-VAE frozen. Reports through `onReport` (about every validateEvery / 10 steps), polls
// `progress` for cancellation (Ctrl-C): a cancelled run saves a checkpoint and returns with
// `interrupted` set. Checkpoints every config.train.checkpointEvery steps; `resumePath`
// continues from one (same architecture required, else a Mismatch error).
Result<TrainSummary> trainModel(const TrainOptions& options, Progress& progress,
                                const std::function<void(const TrainReport&)>& onReport);

}  // namespace ls
