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
                          .transpose(1, 2)
                          .contiguous();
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
    return m_out(x.transpose(1, 2).contiguous());  // [B, F/8, Df] (contiguous: see MotionEncoder)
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

namespace ls::nn {

namespace {
torch::Tensor layerNorm(const torch::Tensor& x, const torch::Tensor& weight,
                        const torch::Tensor& bias, double eps) {
    return at::layer_norm(x, {x.size(-1)}, weight, bias, eps);
}
}  // namespace

PredictorStepper::PredictorStepper(PredictorImpl& p) {
    c10::InferenceMode inference;
    m_past = p.m_config.pastTokens;
    m_dim = p.m_config.fusionHidden;
    m_heads = p.m_config.fusionHeads;
    TORCH_CHECK(!p.m_config.noVq, "PredictorStepper: NoVQ predictors have no token step");
    m_codes = p.m_tokens->weight.size(0);
    for (const auto& module : *p.m_fusion->m_layers) {
        auto* t = module->as<TransformerLayerImpl>();
        AttentionImpl& a = *t->m_attention;
        Layer l;
        l.norm1Weight = t->m_norm1->weight.detach();
        l.norm1Bias = t->m_norm1->bias.detach();
        l.eps1 = t->m_norm1->options.eps();
        l.norm2Weight = t->m_norm2->weight.detach();
        l.norm2Bias = t->m_norm2->bias.detach();
        l.eps2 = t->m_norm2->options.eps();
        l.qkvWeight = torch::cat({a.m_q->weight, a.m_k->weight, a.m_v->weight}, 0).contiguous();
        l.qkvBias = torch::cat({a.m_q->bias, a.m_k->bias, a.m_v->bias}, 0).contiguous();
        l.qWeight = a.m_q->weight.detach();
        l.qBias = a.m_q->bias.detach();
        l.kvWeight = torch::cat({a.m_k->weight, a.m_v->weight}, 0).contiguous();
        l.kvBias = torch::cat({a.m_k->bias, a.m_v->bias}, 0).contiguous();
        l.outWeight = a.m_out->weight.detach();
        l.outBias = a.m_out->bias.detach();
        l.ff1Weight = t->m_ff1->weight.detach();
        l.ff1Bias = t->m_ff1->bias.detach();
        l.ff2Weight = t->m_ff2->weight.detach();
        l.ff2Bias = t->m_ff2->bias.detach();
        m_layers.push_back(std::move(l));
    }
    m_position = p.m_position.detach();
    m_normWeight = p.m_norm->weight.detach();
    m_normBias = p.m_norm->bias.detach();
    m_normEps = p.m_norm->options.eps();
    m_headWeight = p.m_head->weight.detach();
    m_headBias = p.m_head->bias.detach();
    // Layer-0 rows of the past positions: code embedding + position (a masked position
    // contributes zero features: its row is the position alone).
    const torch::Tensor table =
        torch::cat({p.m_tokens->weight.detach(), torch::zeros({1, m_dim})}, 0);  // [K+1, D]
    m_listenerRows = (table.unsqueeze(0) + m_position.narrow(0, 0, m_past).unsqueeze(1))
                         .reshape({m_past * (m_codes + 1), m_dim});
    if (!m_layers.empty()) {
        const Layer& l0 = m_layers.front();
        m_listenerQkv = at::linear(layerNorm(m_listenerRows, l0.norm1Weight, l0.norm1Bias, l0.eps1),
                                   l0.qkvWeight, l0.qkvBias);
    }
    m_rows = m_listenerRows;
    m_rowQkv = m_listenerQkv;
    m_index = torch::zeros({2 * m_past + 1}, torch::kLong);
}

void PredictorStepper::setSpeaker(const torch::Tensor& speaker) {
    c10::InferenceMode inference;
    m_windows = speaker.size(0);
    const torch::Tensor rows = (speaker + m_position.narrow(0, m_past, m_past + 1))
                                   .reshape({m_windows * (m_past + 1), m_dim});
    m_rows = torch::cat({m_listenerRows, rows}, 0);
    if (!m_layers.empty()) {
        const Layer& l0 = m_layers.front();
        m_rowQkv = torch::cat(
            {m_listenerQkv, at::linear(layerNorm(rows, l0.norm1Weight, l0.norm1Bias, l0.eps1),
                                       l0.qkvWeight, l0.qkvBias)},
            0);
    }
}

torch::Tensor PredictorStepper::layer(const Layer& l, const torch::Tensor& x, torch::Tensor qkv,
                                      bool lastOnly) const {
    const int64_t t = x.size(0), d = m_dim, h = m_heads, dh = d / h;
    torch::Tensor q, k, v;
    if (qkv.defined()) {
        q = lastOnly ? qkv.narrow(0, t - 1, 1).narrow(1, 0, d) : qkv.narrow(1, 0, d);
        k = qkv.narrow(1, d, d);
        v = qkv.narrow(1, 2 * d, d);
    } else if (!lastOnly) {
        qkv = at::linear(layerNorm(x, l.norm1Weight, l.norm1Bias, l.eps1), l.qkvWeight, l.qkvBias);
        q = qkv.narrow(1, 0, d);
        k = qkv.narrow(1, d, d);
        v = qkv.narrow(1, 2 * d, d);
    } else {
        const torch::Tensor n = layerNorm(x, l.norm1Weight, l.norm1Bias, l.eps1);
        const torch::Tensor kv = at::linear(n, l.kvWeight, l.kvBias);
        q = at::linear(n.narrow(0, t - 1, 1), l.qWeight, l.qBias);
        k = kv.narrow(1, 0, d);
        v = kv.narrow(1, d, d);
    }
    const int64_t tq = q.size(0);
    const torch::Tensor qh = q.reshape({tq, h, dh}).transpose(0, 1);  // [H, Tq, Dh]
    const torch::Tensor kh = k.reshape({t, h, dh}).transpose(0, 1);   // [H, T, Dh]
    const torch::Tensor vh = v.reshape({t, h, dh}).transpose(0, 1);
    const torch::Tensor scores = batchedMatmul(qh, kh, true) / std::sqrt(double(dh));  // [H, Tq, T]
    const torch::Tensor attended = batchedMatmul(torch::softmax(scores, -1), vh, false);
    const torch::Tensor a =
        at::linear(attended.transpose(0, 1).reshape({tq, d}), l.outWeight, l.outBias);
    const torch::Tensor y = (lastOnly ? x.narrow(0, t - 1, 1) : x) + a;
    return y + at::linear(at::gelu(at::linear(layerNorm(y, l.norm2Weight, l.norm2Bias, l.eps2),
                                              l.ff1Weight, l.ff1Bias)),
                          l.ff2Weight, l.ff2Bias);
}

torch::Tensor PredictorStepper::logits(int64_t window, const int64_t* pastCodes) {
    c10::InferenceMode inference;
    TORCH_CHECK(window >= 0 && window < m_windows, "PredictorStepper: window out of range");
    int64_t* index = m_index.data_ptr<int64_t>();
    for (int64_t j = 0; j < m_past; ++j) {
        const int64_t c = pastCodes[j];
        index[j] = j * (m_codes + 1) + (c >= 0 && c < m_codes ? c : m_codes);
    }
    const int64_t speakerBase = m_past * (m_codes + 1) + window * (m_past + 1);
    for (int64_t i = 0; i <= m_past; ++i)
        index[m_past + i] = speakerBase + i;
    torch::Tensor x = m_rows.index_select(0, m_index);  // [2P+1, D]
    torch::Tensor qkv = m_rowQkv.defined() ? m_rowQkv.index_select(0, m_index) : torch::Tensor();
    const size_t n = m_layers.size();
    if (n == 0)
        x = x.narrow(0, x.size(0) - 1, 1);
    for (size_t i = 0; i < n; ++i)
        x = layer(m_layers[i], x, i == 0 ? qkv : torch::Tensor(), i + 1 == n);
    return at::linear(layerNorm(x, m_normWeight, m_normBias, m_normEps), m_headWeight, m_headBias)
        .view({-1});  // [K]
}

}  // namespace ls::nn
