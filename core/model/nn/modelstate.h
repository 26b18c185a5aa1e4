#pragma once

#include <map>
#include <string>

#include <torch/torch.h>

#include "core/base/json.h"
#include "core/model/modelconfig.h"
#include "core/model/nn/predictor.h"
#include "core/model/nn/vqvae.h"
#include "core/motion/normstats.h"

namespace ls::nn {

// Everything a bundle holds, as live torch modules.
struct ModelState {
    ModelConfig config;
    VqVae vq{nullptr};
    Predictor predictor{nullptr};
    NormStats listenerStats, speakerStats, audioStats;
    std::string predictorPairedWith;  // vq hash at the time the predictor was trained
    Json provenance = Json::object();
    // Optimiser state and training progress, kept in checkpoints only (empty in final bundles).
    std::map<std::string, std::string> blobs;
    Json training = Json::object();

    explicit ModelState(const ModelConfig& c);
};

// All parameters and buffers of a module, by dotted name, in a stable order.
std::vector<std::pair<std::string, torch::Tensor>> namedTensors(torch::nn::Module& module);
// FNV-1a over names, shapes and float32 bytes of the module's tensors.
std::string tensorHash(torch::nn::Module& module);

}  // namespace ls::nn
