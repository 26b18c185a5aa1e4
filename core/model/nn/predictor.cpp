#include "core/model/nn/predictor.h"

#include "core/model/nn/vqvae.h"

namespace ls::nn {

namespace F = torch::nn::functional;

namespace {
constexpr int64_t kMelBins = 128;
constexpr int64_t kAudioPerFrame = 4;
}  // namespace

SpeakerEncoderImpl::SpeakerEncoderImpl(const PredictorConfig& c) : m_config(c) {
    const int64_t h = c.speakerHidden, frames = c.speakerFrames();
    const bool audio = c.speakerInput != SpeakerInput::Motion;
    const bool motion = c.speakerInput != SpeakerInput::Audio;
    if (c.speakerInput == SpeakerInput::Concat) {
        m_audioIn = register_module("in", torch::nn::Linear(kMelBins + kMotionChannels, h));
        m_audioPosition = register_parameter("position", torch::randn({frames, h}) * 0.02);
    } else {
        if (audio) {
            m_audioIn = register_module("audio_in", torch::nn::Linear(kMelBins, h));
            m_audioPosition =
                register_parameter("audio_position", torch::randn({frames, h}) * 0.02);
        }
        if (motion) {
            m_motionIn = register_module("motion_in", torch::nn::Linear(kMotionChannels, h));
            m_motionPosition =
                register_parameter("motion_position", torch::randn({frames, h}) * 0.02);
        }
    }
    m_layers = register_module("layers", torch::nn::ModuleList());
    for (int i = 0; i < c.speakerLayers; ++i) {
        if (c.speakerInput == SpeakerInput::CrossAttention)
            m_layers->push_back(CrossModalLayer(h, c.speakerHeads, c.speakerFfn));
        else
            m_layers->push_back(TransformerLayer(h, c.speakerHeads, c.speakerFfn, c.dropout));
    }
    m_compressor = register_module("compressor", torch::nn::ModuleList());
    for (int i = 0; i < 3; ++i)
        m_compressor->push_back(ConvBlock(h, h, 2, false));  // 8 frames -> 1 token
    m_out = register_module("out", torch::nn::Linear(h, c.fusionHidden));
}

torch::Tensor SpeakerEncoderImpl::forward(const torch::Tensor& audio, const torch::Tensor& motion) {
    torch::Tensor pooledAudio;
    if (audio.defined())  // [B, 4F, 128] -> [B, F, 128]: max over the 4 mel frames of each motion
                          // frame
        pooledAudio = F::max_pool1d(audio.transpose(1, 2), F::MaxPool1dFuncOptions(kAudioPerFrame))
                          .transpose(1, 2);
    torch::Tensor x;
    switch (m_config.speakerInput) {
        case SpeakerInput::Concat:
            x = m_audioIn(torch::cat({pooledAudio, motion}, 2)) + m_audioPosition;
            break;
        case SpeakerInput::Audio:
            x = m_audioIn(pooledAudio) + m_audioPosition;
            break;
        case SpeakerInput::Motion:
            x = m_motionIn(motion) + m_motionPosition;
            break;
        case SpeakerInput::CrossAttention: {
            const torch::Tensor query =
                m_audioIn(pooledAudio) + m_audioPosition;  // raw audio queries
            x = m_motionIn(motion) + m_motionPosition;
            for (const auto& layer : *m_layers)
                x = layer->as<CrossModalLayer>()->forward(query, x);
            break;
        }
    }
    if (m_config.speakerInput != SpeakerInput::CrossAttention)
        for (const auto& layer : *m_layers)
            x = layer->as<TransformerLayer>()->forward(x);
    x = x.transpose(1, 2);  // [B, H, F]
    for (const auto& block : *m_compressor)
        x = block->as<ConvBlock>()->forward(x);
    return m_out(x.transpose(1, 2));  // [B, F/8, Df]
}

PredictorImpl::PredictorImpl(const PredictorConfig& c, int64_t codebookSize) : m_config(c) {
    const int64_t d = c.fusionHidden, p = c.pastTokens;
    m_speaker = register_module("speaker", SpeakerEncoder(c));
    if (c.noVq)
        m_pastMotion =
            register_module("past_motion", torch::nn::Linear(kWindowFrames * kMotionChannels, d));
    else
        m_tokens = register_module("tokens", torch::nn::Embedding(codebookSize, d));
    m_position = register_parameter("position", torch::randn({2 * p + 1, d}) * 0.02);
    m_fusion = register_module(
        "fusion", Transformer(c.fusionLayers, d, c.fusionHeads, c.fusionFfn, c.dropout));
    m_norm = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({d})));
    m_head = register_module(
        "head", torch::nn::Linear(d, c.noVq ? kWindowFrames * kMotionChannels : codebookSize));
}

torch::Tensor PredictorImpl::forward(const torch::Tensor& speaker, const torch::Tensor& past,
                                     const torch::Tensor& visible) {
    torch::Tensor listener = m_config.noVq ? m_pastMotion(past) : m_tokens(past);  // [B, P, Df]
    listener =
        listener * visible.unsqueeze(-1).to(listener.dtype());  // masked windows: zero features
    if (m_config.dropout > 0 && is_training())
        listener = torch::dropout(listener, m_config.dropout, true);
    torch::Tensor x = torch::cat({listener, speaker}, 1) + m_position;  // [B, 2P+1, Df]
    x = m_norm(m_fusion(x));
    // The last speaker token covers the window being predicted; its output carries the logits.
    return m_head(x.select(1, x.size(1) - 1));
}

}  // namespace ls::nn
