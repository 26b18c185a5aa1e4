#include "core/model/nn/predictor.h"

#include "core/model/nn/vqvae.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

namespace ls::nn {

namespace F = torch::nn::functional;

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
        pooledAudio =
            F::max_pool1d(audio.transpose(1, 2), F::MaxPool1dFuncOptions(kAudioPerMotionFrame))
                .transpose(1, 2)
                .contiguous();
    torch::Tensor x;
    switch (m_config.speakerInput) {
        case SpeakerInput::Concat:
            x = dense(m_audioIn, torch::cat({pooledAudio, motion}, 2)) + m_audioPosition;
            break;
        case SpeakerInput::Audio:
            x = dense(m_audioIn, pooledAudio) + m_audioPosition;
            break;
        case SpeakerInput::Motion:
            x = dense(m_motionIn, motion) + m_motionPosition;
            break;
        case SpeakerInput::CrossAttention: {
            const torch::Tensor query =
                dense(m_audioIn, pooledAudio) + m_audioPosition;  // raw audio queries
            x = dense(m_motionIn, motion) + m_motionPosition;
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
    return dense(m_out,
                 x.transpose(1, 2).contiguous());  // [B, F/8, Df] (contiguous: see MotionEncoder)
}

PredictorImpl::PredictorImpl(const PredictorConfig& c, int64_t codebookSize, int64_t faceCodes)
    : m_config(c), m_faceCodes(c.noVq ? 0 : faceCodes) {
    const int64_t d = c.fusionHidden, p = c.pastTokens;
    TORCH_CHECK(m_faceCodes <= 0 || codebookSize % m_faceCodes == 0, "Predictor: ", codebookSize,
                " codes are not a multiple of ", m_faceCodes, " face codes");
    const int64_t headCodes = m_faceCodes > 0 ? codebookSize / m_faceCodes : codebookSize;
    m_speaker = register_module("speaker", SpeakerEncoder(c));
    if (c.noVq)
        m_pastMotion =
            register_module("past_motion", torch::nn::Linear(kWindowFrames * kMotionChannels, d));
    else
        m_tokens = register_module("tokens", torch::nn::Embedding(headCodes, d));
    if (m_faceCodes > 0) {
        m_faceTokens = register_module("face_tokens", torch::nn::Embedding(m_faceCodes, d));
        m_faceHead = register_module("face_head", torch::nn::Linear(d, m_faceCodes));
    }
    m_position = register_parameter("position", torch::randn({2 * p + 1, d}) * 0.02);
    m_fusion = register_module(
        "fusion", Transformer(c.fusionLayers, d, c.fusionHeads, c.fusionFfn, c.dropout));
    m_norm = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({d})));
    m_head = register_module(
        "head", torch::nn::Linear(d, c.noVq ? kWindowFrames * kMotionChannels : headCodes));
}

torch::Tensor PredictorImpl::embed(const torch::Tensor& past) {
    if (m_faceCodes <= 0)
        return m_tokens(past);
    return m_tokens(past.div(m_faceCodes, "floor")) + m_faceTokens(past.remainder(m_faceCodes));
}

namespace {
// Rows [H, ...] and [F, ...] -> [H * F, ...]: row h * F + f is head[h] + face[f].
torch::Tensor pairSums(const torch::Tensor& head, const torch::Tensor& face) {
    torch::Tensor sum = head.unsqueeze(1) + face.unsqueeze(0);
    std::vector<int64_t> shape = sum.sizes().vec();
    shape.erase(shape.begin());
    shape[0] = head.size(0) * face.size(0);
    return sum.reshape(shape);
}
}  // namespace

torch::Tensor PredictorImpl::tokenTable() {
    if (m_faceCodes <= 0)
        return m_tokens->weight;
    return pairSums(m_tokens->weight, m_faceTokens->weight);
}

torch::Tensor PredictorImpl::headWeight() {
    if (m_faceCodes <= 0)
        return m_head->weight;
    return pairSums(m_head->weight, m_faceHead->weight);
}

torch::Tensor PredictorImpl::headBias() {
    if (m_faceCodes <= 0)
        return m_head->bias;
    return pairSums(m_head->bias, m_faceHead->bias);
}

torch::Tensor PredictorImpl::forward(const torch::Tensor& speaker, const torch::Tensor& past,
                                     const torch::Tensor& visible) {
    torch::Tensor listener = m_config.noVq ? dense(m_pastMotion, past) : embed(past);  // [B, P, Df]
    listener =
        listener * visible.unsqueeze(-1).to(listener.dtype());  // masked windows: zero features
    if (m_config.dropout > 0 && is_training())
        listener = nn::dropout(listener, m_config.dropout);
    torch::Tensor x = torch::cat({listener, speaker}, 1) + m_position;  // [B, 2P+1, Df]
    x = m_norm(m_fusion(x));
    // The last speaker token covers the window being predicted; its output carries the logits.
    const torch::Tensor last = x.select(1, x.size(1) - 1);
    if (m_faceCodes <= 0)
        return dense(m_head, last);
    // A factored code's logit: its head's plus its face's ([B, H] and [B, F] -> [B, H * F]).
    const torch::Tensor head = dense(m_head, last), face = dense(m_faceHead, last);
    return (head.unsqueeze(2) + face.unsqueeze(1)).reshape({last.size(0), -1});
}

}  // namespace ls::nn

namespace ls::nn {

namespace {
torch::Tensor layerNorm(const torch::Tensor& x, const torch::Tensor& weight,
                        const torch::Tensor& bias, double eps) {
    return at::layer_norm(x, {x.size(-1)}, weight, bias, eps);
}
}  // namespace

PredictorStepper::PredictorStepper(PredictorImpl& p, int64_t firstWindow)
    : m_first(firstWindow), m_windows(firstWindow) {
    c10::InferenceMode inference;
    m_past = p.m_config.pastTokens;
    m_dim = p.m_config.fusionHidden;
    m_heads = p.m_config.fusionHeads;
    TORCH_CHECK(!p.m_config.noVq, "PredictorStepper: NoVQ predictors have no token step");
    const torch::Tensor table = p.tokenTable().detach();  // [K, D]
    m_codes = table.size(0);
    for (const auto& module : *p.m_fusion->m_layers) {
        m_layers.emplace_back(*module->as<TransformerLayerImpl>());
        m_ffn = std::max(m_ffn, m_layers.back().ffn);
    }
    m_position = p.m_position.detach();
    m_normWeight = p.m_norm->weight.detach();
    m_normBias = p.m_norm->bias.detach();
    m_normEps = p.m_norm->options.eps();
    m_headWeight = p.headWeight().detach().contiguous();
    m_headBias = p.headBias().detach().contiguous();
    if (p.m_faceCodes > 0) {
        m_partWeight =
            torch::cat({p.m_head->weight, p.m_faceHead->weight}, 0).detach().contiguous();
        m_partBias = torch::cat({p.m_head->bias, p.m_faceHead->bias}, 0).detach().contiguous();
        m_parts = m_partWeight.size(0);
    }
    // Layer-0 rows of the past positions: code embedding + position (a masked position
    // contributes zero features: its row is the position alone).
    const torch::Tensor rows = torch::cat({table, torch::zeros({1, m_dim})}, 0);  // [K+1, D]
    m_listener.rows = (rows.unsqueeze(0) + m_position.narrow(0, 0, m_past).unsqueeze(1))
                          .reshape({m_past * (m_codes + 1), m_dim});
    if (!m_layers.empty()) {
        const Layer& l0 = m_layers.front();
        m_listener.qkv = dense(layerNorm(m_listener.rows, l0.norm1Weight, l0.norm1Bias, l0.eps1),
                               l0.qkvWeight, l0.qkvBias);
    }
    m_null = makeBlock(torch::zeros({1, m_past + 1, m_dim}), -1);
    if (!m_layers.empty()) {  // the null speaker's projections, once
        const Layer& l0 = m_layers.front();
        m_null.qkv = dense(layerNorm(m_null.rows, l0.norm1Weight, l0.norm1Bias, l0.eps1),
                           l0.qkvWeight, l0.qkvBias)
                         .contiguous();
    }
    // One set of buffers per sequence (a guided step: the speaker's and the null's).
    const size_t t = size_t(2 * m_past + 1), d = size_t(m_dim);
    for (Work& w : m_work) {
        w.x.assign(t * d, 0.0f);
        w.n.assign(t * d, 0.0f);
        w.y.assign(t * d, 0.0f);
        w.qkv.assign(t * 3 * d, 0.0f);
        w.ff.assign(t * size_t(m_ffn), 0.0f);
        w.probs.assign(t, 0.0f);
    }
}

PredictorStepper::Block PredictorStepper::makeBlock(const torch::Tensor& speaker,
                                                    int64_t firstWindow) const {
    c10::InferenceMode inference;
    TORCH_CHECK(speaker.dim() == 3 && speaker.size(1) == m_past + 1 && speaker.size(2) == m_dim,
                "PredictorStepper: speaker tokens must be [W, P+1, D]");
    Block b;
    b.firstWindow = firstWindow;
    b.windows = speaker.size(0);
    // The rows only: a step projects its window's P+1 rows itself (a 30-minute clip's
    // projections would be another ~80 MB).
    b.rows = (speaker + m_position.narrow(0, m_past, m_past + 1))
                 .reshape({b.windows * (m_past + 1), m_dim})
                 .contiguous();
    return b;
}

void PredictorStepper::setSpeaker(const torch::Tensor& speaker) {
    m_blocks.clear();
    m_windows = m_first;
    appendSpeaker(speaker);
}

void PredictorStepper::appendSpeaker(const torch::Tensor& speaker) {
    if (speaker.size(0) == 0)
        return;
    m_blocks.push_back(makeBlock(speaker, m_windows));
    m_windows += speaker.size(0);
}

void PredictorStepper::appendBlocksOf(PredictorStepper&& other) {
    TORCH_CHECK(other.m_first == m_windows, "PredictorStepper: blocks start at window ",
                other.m_first, ", this stepper ends at ", m_windows);
    for (Block& b : other.m_blocks)
        m_blocks.push_back(std::move(b));
    m_windows = other.m_windows;
    other.m_blocks.clear();
    other.m_windows = other.m_first;
}

namespace {

// Row-wise LayerNorm (biased variance, as torch's): y[r] = (x[r] - mean) / sqrt(var + eps) w + b.
void layerNormRows(const float* x, int64_t rows, int64_t d, const float* w, const float* b,
                   double eps, float* y) {
    for (int64_t r = 0; r < rows; ++r) {
        const float* xr = x + r * d;
        double mean = 0;
        for (int64_t i = 0; i < d; ++i)
            mean += xr[i];
        mean /= double(d);
        double var = 0;
        for (int64_t i = 0; i < d; ++i)
            var += (xr[i] - mean) * (xr[i] - mean);
        const double rstd = 1.0 / std::sqrt(var / double(d) + eps);
        float* yr = y + r * d;
        for (int64_t i = 0; i < d; ++i)
            yr[i] = float((xr[i] - mean) * rstd) * w[i] + b[i];
    }
}

const float* ptr(const torch::Tensor& t) {
    return t.data_ptr<float>();
}

}  // namespace

void PredictorStepper::layer(const Layer& l, bool qkvReady, bool lastOnly, Work& w) const {
    const int64_t t = 2 * m_past + 1, d = m_dim, h = m_heads, dh = d / h, f = l.ffn;
    float *x = w.x.data(), *n = w.n.data(), *qkv = w.qkv.data(), *y = w.y.data();
    if (!qkvReady) {
        layerNormRows(x, t, d, ptr(l.norm1Weight), ptr(l.norm1Bias), l.eps1, n);
        if (lastOnly) {  // keys and values of every row, the query of the last row only
            // (rows [0, D) of the stacked weights are Q's, [D, 3D) K's and V's)
            const float *wt = ptr(l.qkvWeight), *b = ptr(l.qkvBias);
            fillRows(qkv + d, t, 2 * d, 3 * d, b + d);
            sgemm(false, true, t, 2 * d, d, n, d, wt + d * d, d, 1.0f, qkv + d, 3 * d);
            const int64_t r = t - 1;
            fillRows(qkv + r * 3 * d, 1, d, 3 * d, b);
            sgemm(false, true, 1, d, d, n + r * d, d, wt, d, 1.0f, qkv + r * 3 * d, 3 * d);
        } else {
            fillRows(qkv, t, 3 * d, 3 * d, ptr(l.qkvBias));
            sgemm(false, true, t, 3 * d, d, n, d, ptr(l.qkvWeight), d, 1.0f, qkv, 3 * d);
        }
    }
    // Attention of the query rows [first, t) over the t rows, per head: a handful of rows, so
    // plain loops (a product call would cost more than its arithmetic). Output row i goes to
    // row i.
    const int64_t first = lastOnly ? t - 1 : 0, rows = t - first;
    const float scale = float(1.0 / std::sqrt(double(dh)));
    float* attended = n;  // the normalised rows are consumed: reuse their buffer
    float* p = w.probs.data();
    for (int64_t i = 0; i < rows; ++i) {
        const float* q = qkv + (first + i) * 3 * d;
        for (int64_t hh = 0; hh < h; ++hh) {
            const int64_t o = hh * dh;
            float top = -std::numeric_limits<float>::infinity();
            for (int64_t j = 0; j < t; ++j) {
                const float* k = qkv + j * 3 * d + d;
                float s = 0;
                for (int64_t e = 0; e < dh; ++e)
                    s += q[o + e] * k[o + e];
                p[j] = s * scale;
                top = std::max(top, p[j]);
            }
            float sum = 0;
            for (int64_t j = 0; j < t; ++j)
                sum += (p[j] = std::exp(p[j] - top));
            float* a = attended + i * d + o;
            std::fill(a, a + dh, 0.0f);
            for (int64_t j = 0; j < t; ++j) {
                const float* v = qkv + j * 3 * d + 2 * d;
                const float wj = p[j] / sum;
                for (int64_t e = 0; e < dh; ++e)
                    a[e] += wj * v[o + e];
            }
        }
    }
    // y = x + attended W_out^T + b_out (the query rows), then x = y + FFN(LN(y)).
    for (int64_t i = 0; i < rows; ++i) {
        const float *xr = x + (first + i) * d, *b = ptr(l.outBias);
        float* yr = y + i * d;
        for (int64_t e = 0; e < d; ++e)
            yr[e] = xr[e] + b[e];
    }
    sgemm(false, true, rows, d, d, attended, d, ptr(l.outWeight), d, 1.0f, y, d);
    layerNormRows(y, rows, d, ptr(l.norm2Weight), ptr(l.norm2Bias), l.eps2, n);
    float* hidden = w.ff.data();
    fillRows(hidden, rows, f, f, ptr(l.ff1Bias));
    sgemm(false, true, rows, f, d, n, d, ptr(l.ff1Weight), d, 1.0f, hidden, f);
    for (int64_t i = 0; i < rows * f; ++i)  // exact (erf) GELU, as F::gelu
        hidden[i] = 0.5f * hidden[i] * (1.0f + std::erf(hidden[i] * float(M_SQRT1_2)));
    for (int64_t i = 0; i < rows; ++i) {
        const float* b = ptr(l.ff2Bias);
        for (int64_t e = 0; e < d; ++e)
            x[i * d + e] = y[i * d + e] + b[e];
    }
    sgemm(false, true, rows, d, f, hidden, f, ptr(l.ff2Weight), f, 1.0f, x, d);
}

torch::Tensor PredictorStepper::logits(int64_t window, const int64_t* pastCodes) {
    TORCH_CHECK(window >= m_first && window < m_windows, "PredictorStepper: window out of range");
    return run(window, pastCodes, false, false);
}

torch::Tensor PredictorStepper::guidedLogits(int64_t window, const int64_t* pastCodes) {
    TORCH_CHECK(window >= m_first && window < m_windows, "PredictorStepper: window out of range");
    return run(window, pastCodes, true, false);
}

torch::Tensor PredictorStepper::logitParts(int64_t window, const int64_t* pastCodes) {
    TORCH_CHECK(window >= m_first && window < m_windows, "PredictorStepper: window out of range");
    return m_parts > 0 ? run(window, pastCodes, false, true) : torch::Tensor();
}

torch::Tensor PredictorStepper::guidedLogitParts(int64_t window, const int64_t* pastCodes) {
    TORCH_CHECK(window >= m_first && window < m_windows, "PredictorStepper: window out of range");
    return m_parts > 0 ? run(window, pastCodes, true, true) : torch::Tensor();
}

void PredictorStepper::runSequence(int64_t window, const int64_t* pastCodes, int64_t sq, Work& w,
                                   float* out, bool parts) const {
    const int64_t t = 2 * m_past + 1, d = m_dim;
    // Layer-0 rows: the past codes' (listener table), then the speaker's: the block holding the
    // window for sequence 0, the null speaker's for sequence 1.
    const float* listenerRows = ptr(m_listener.rows);
    const float* listenerQkv = m_listener.qkv.defined() ? ptr(m_listener.qkv) : nullptr;
    for (int64_t j = 0; j < m_past; ++j) {
        const int64_t c = pastCodes[j];
        const int64_t row = j * (m_codes + 1) + (c >= 0 && c < m_codes ? c : m_codes);
        std::copy_n(listenerRows + row * d, d, w.x.data() + j * d);
        if (listenerQkv)
            std::copy_n(listenerQkv + row * 3 * d, 3 * d, w.qkv.data() + j * 3 * d);
    }
    const Block* b = &m_null;
    int64_t base = 0;
    if (sq == 0) {  // blocks are in window order
        const auto it =
            std::upper_bound(m_blocks.begin(), m_blocks.end(), window,
                             [](int64_t value, const Block& x) { return value < x.firstWindow; });
        b = &*(it - 1);
        base = (window - b->firstWindow) * (m_past + 1);
    }
    std::copy_n(ptr(b->rows) + base * d, (m_past + 1) * d, w.x.data() + m_past * d);
    if (!m_layers.empty()) {
        float* qkv = w.qkv.data() + m_past * 3 * d;
        if (b->qkv.defined()) {
            std::copy_n(ptr(b->qkv) + base * 3 * d, (m_past + 1) * 3 * d, qkv);
        } else {  // layer 0's projections of the window's own speaker rows
            const Layer& l0 = m_layers.front();
            const int64_t rows = m_past + 1;
            layerNormRows(w.x.data() + m_past * d, rows, d, ptr(l0.norm1Weight), ptr(l0.norm1Bias),
                          l0.eps1, w.n.data());
            fillRows(qkv, rows, 3 * d, 3 * d, ptr(l0.qkvBias));
            sgemm(false, true, rows, 3 * d, d, w.n.data(), d, ptr(l0.qkvWeight), d, 1.0f, qkv,
                  3 * d);
        }
    }
    const size_t n = m_layers.size();
    for (size_t i = 0; i < n; ++i)
        layer(m_layers[i], i == 0, i + 1 == n, w);
    // The predicted-token row: row 0 after the last layer (which computes that row only), the
    // last input row without layers.
    const float* last = n == 0 ? w.x.data() + (t - 1) * d : w.x.data();
    layerNormRows(last, 1, d, ptr(m_normWeight), ptr(m_normBias), m_normEps, w.n.data());
    const int64_t width = parts ? m_parts : m_codes;
    const torch::Tensor& weight = parts ? m_partWeight : m_headWeight;
    fillRows(out, 1, width, width, ptr(parts ? m_partBias : m_headBias));
    sgemm(false, true, 1, width, d, w.n.data(), d, ptr(weight), d, 1.0f, out, width);
}

torch::Tensor PredictorStepper::run(int64_t window, const int64_t* pastCodes, bool withNull,
                                    bool parts) {
    // Each sequence's products are of 9 rows: single-threaded (a second thread inside one costs
    // more than it saves); a guided step's two sequences take a thread each where allowed.
    const bool twoThreads = withNull && omp_get_max_threads() >= 2;
    SingleThreaded oneThread;
    const int64_t seqs = withNull ? 2 : 1;
    const int64_t width = parts ? m_parts : m_codes;
    torch::Tensor out = torch::empty({seqs, width}, torch::kFloat);
    float* o = out.data_ptr<float>();
    if (!twoThreads) {
        for (int64_t sq = 0; sq < seqs; ++sq)
            runSequence(window, pastCodes, sq, m_work[sq], o + sq * width, parts);
    } else {
        // An exception must not leave an OpenMP region: each thread keeps its own.
        std::exception_ptr failed[2];
#pragma omp parallel for num_threads(2) schedule(static, 1)
        for (int64_t sq = 0; sq < 2; ++sq) {
            try {
                runSequence(window, pastCodes, sq, m_work[sq], o + sq * width, parts);
            } catch (...) {
                failed[sq] = std::current_exception();
            }
        }
        for (const std::exception_ptr& e : failed)
            if (e)
                std::rethrow_exception(e);
    }
    return withNull ? out : out[0];  // [2, K] or [K] (parts: H + F)
}

}  // namespace ls::nn
