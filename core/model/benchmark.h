#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "core/model/modelconfig.h"
#include "core/motion/motionsequence.h"

namespace ls {

// Figures printed by `listener-cli bench` (docs/model.md, "Benchmark"). Times in milliseconds
// unless named otherwise; all on the calling thread's torch thread count.
struct ModelBenchmark {
    std::string config;
    int threads = 0;
    double vqParamsMillions = 0, predictorParamsMillions = 0;
    // Batch-1 anchors, as measured for the reference PyTorch code.
    double vqEncode32Ms = 0, vqDecode32Ms = 0, predictorForwardMs = 0, fullStepMs = 0;
    // One span decoded as the Generator decodes it: through the decoder runner, on one thread.
    double vqDecodeSpanMs = 0;
    // Editing and generation with the Generator.
    double resampleP50Ms = 0, resampleP95Ms = 0;  // one window, including re-decoding its motion
    double generate60sSeconds = 0;  // speaker encoding + all windows + decoding, second run
    // The first generation in the process: fresh memory is page-faulted in on first use.
    double generate60sColdSeconds = 0;
    // Where the 60 s generation's time went (GeneratorProfile).
    double speakerEncodeMs = 0;  // the whole clip's speaker side, batched
    double stepMsPerWindow = 0;  // one predictor step
    double decodeMs = 0;         // all spans, batched
    double decodeMsPerSpan = 0;  // the same per span
    int windows = 0, spans = 0;  // of the 60 s clip
    // Resampling: mean predictor steps and spans decoded per resample (the re-derivation stops
    // once pastTokens consecutive tokens are unchanged, which depends on the weights).
    double resampleStepsMean = 0, resampleSpansMean = 0;
    // Resampling a window whose next pastTokens windows are pinned, so re-derivation stops
    // there whatever the weights (the best case a trained model's edits approach).
    double resampleBoundedP50Ms = 0, resampleBoundedP95Ms = 0;
    // The same resample figures on a real speaker clip (BenchClip), beside those on noise: how
    // far a resample's change runs on depends on the input. 0 without a clip.
    std::string clipLabel;
    double clipResampleP50Ms = 0, clipResampleP95Ms = 0;
    double clipResampleStepsMean = 0, clipResampleSpansMean = 0;
    // Where a resample's time goes on that clip, mean ms per resample: all of it, the predictor
    // steps, the span decoding and the cross-fading (GeneratorProfile); the rest is sampling and
    // bookkeeping.
    double clipResampleMeanMs = 0, clipResampleStepMs = 0, clipResampleDecodeMs = 0,
           clipResampleAssembleMs = 0;
    // Training throughput at batch 32.
    double vqTrainSequencesPerSecond = 0, predictorTrainSequencesPerSecond = 0;
    double vqTrainForwardMs = 0, vqTrainBackwardMs = 0, vqTrainOptimizerMs = 0;  // one VQ step
    double gemmGflops = 0;   // a large float32 matrix product (libtorch, OpenBLAS), for scale
    double denseGflops = 0;  // the same through the model's nn::dense (oneDNN)
    double peakRssMiB = 0;
    std::string
        generationModel;  // the bundle id used for generation/resample ("untrained" if none)
};

// A speaker clip to resample on (a trained bundle only): mel features for the bundle's audio
// config (MelSpectrogram::computeForMotion) and the speaker's motion.
struct BenchClip {
    std::string label;
    Eigen::MatrixXf mel;
    MotionSequence speaker;
};

// Runs the benchmark on an untrained model of `config` (timings do not depend on the weights).
// `quick` shortens every loop (for tests); the figures are then rough.
// `trained`, when given (and of the same architecture), is used for the generation and resample
// figures, whose cost depends on how peaked the distributions are.
// `cpuTime` times with this process's CPU time instead of the wall clock (the breakdown from
// GeneratorProfile stays on the wall clock): on a shared machine, with one thread, it leaves out
// the time other programs hold the cores. `clip` (with `trained`) adds the clip resample figures.
ModelBenchmark runModelBenchmark(const ModelConfig& config, int threads, bool quick = false,
                                 std::shared_ptr<const class ModelBundle> trained = nullptr,
                                 bool cpuTime = false, const BenchClip* clip = nullptr);

}  // namespace ls
