#pragma once

#include <torch/torch.h>

#include "core/model/modelconfig.h"
#include "core/model/nn/layers.h"

namespace ls::nn {

// Speaker audio + motion over one prediction context (pastTokens + 1 windows) -> pastTokens + 1
// speaker tokens. Independent of listener tokens, so a whole clip is encoded once, batched.
class SpeakerEncoderImpl : public torch::nn::Module {
public:
    SpeakerEncoderImpl(const PredictorConfig& config);
    // audio [B, 4F, 128] and motion [B, F, 56] with F = config.speakerFrames(); the input the
    // variant ignores may be undefined. Returns [B, pastTokens + 1, fusionHidden].
    torch::Tensor forward(const torch::Tensor& audio, const torch::Tensor& motion);

private:
    PredictorConfig m_config;
    torch::nn::Linear m_audioIn{nullptr}, m_motionIn{nullptr};
    torch::Tensor m_audioPosition, m_motionPosition;  // [F, hidden]
    torch::nn::ModuleList m_layers;
    torch::nn::ModuleList m_compressor;  // stride-2 conv blocks: F -> F / 8
    torch::nn::Linear m_out{nullptr};
};
TORCH_MODULE(SpeakerEncoder);

// Fuses past listener tokens with speaker tokens and predicts the next window: logits over the
// codebook, or (NoVQ) the next window's normalised motion.
class PredictorImpl : public torch::nn::Module {
public:
    PredictorImpl(const PredictorConfig& config, int64_t codebookSize);
    // speaker [B, P+1, Df] from SpeakerEncoder; past [B, P] int64 token ids (NoVQ: [B, P, 8*56]
    // float motion windows); visible [B, P] bool (false = masked, contributes zero features).
    // Returns [B, K] logits (NoVQ: [B, 8*56]).
    torch::Tensor forward(const torch::Tensor& speaker, const torch::Tensor& past,
                          const torch::Tensor& visible);
    SpeakerEncoder speakerEncoder() const { return m_speaker; }

private:
    PredictorConfig m_config;
    SpeakerEncoder m_speaker{nullptr};
    torch::nn::Embedding m_tokens{nullptr};
    torch::nn::Linear m_pastMotion{nullptr};
    torch::Tensor m_position;  // [2P+1, Df]
    Transformer m_fusion{nullptr};
    torch::nn::LayerNorm m_norm{nullptr};
    torch::nn::Linear m_head{nullptr};
};
TORCH_MODULE(Predictor);

}  // namespace ls::nn
