#pragma once

#include <memory>
#include <string>

#include "core/model/modelconfig.h"

namespace ls {

// Figures printed by `listener-cli bench` (docs/model.md, "Benchmark"). Times in milliseconds
// unless named otherwise; all on the calling thread's torch thread count.
struct ModelBenchmark {
    std::string config;
    int threads = 0;
    double vqParamsMillions = 0, predictorParamsMillions = 0;
    // Batch-1 anchors, as measured for the reference PyTorch code.
    double vqEncode32Ms = 0, vqDecode32Ms = 0, predictorForwardMs = 0, fullStepMs = 0;
    // Editing and generation with the Generator.
    double resampleP50Ms = 0, resampleP95Ms = 0;  // one window, including re-decoding its motion
    double generate60sSeconds = 0;                // speaker encoding + all windows + decoding
    // Training throughput at batch 32.
    double vqTrainSequencesPerSecond = 0, predictorTrainSequencesPerSecond = 0;
    double peakRssMiB = 0;
    std::string
        generationModel;  // the bundle id used for generation/resample ("untrained" if none)
};

// Runs the benchmark on an untrained model of `config` (timings do not depend on the weights).
// `quick` shortens every loop (for tests); the figures are then rough.
// `trained`, when given (and of the same architecture), is used for the generation and resample
// figures, whose cost depends on how peaked the distributions are.
ModelBenchmark runModelBenchmark(const ModelConfig& config, int threads, bool quick = false,
                                 std::shared_ptr<const class ModelBundle> trained = nullptr);

}  // namespace ls
