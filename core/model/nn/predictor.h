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
    // `faceCodes` > 0: the codes are a factored VQ-VAE's (head * faceCodes + face), and a code's
    // embedding and logit are sums of a head part and a face part (VqVaeConfig::faceCodes).
    PredictorImpl(const PredictorConfig& config, int64_t codebookSize, int64_t faceCodes = 0);
    // speaker [B, P+1, Df] from SpeakerEncoder; past [B, P] int64 token ids (NoVQ: [B, P, 8*56]
    // float motion windows); visible [B, P] bool (false = masked, contributes zero features).
    // Returns [B, K] logits (NoVQ: [B, 8*56]).
    torch::Tensor forward(const torch::Tensor& speaker, const torch::Tensor& past,
                          const torch::Tensor& visible);
    SpeakerEncoder speakerEncoder() const { return m_speaker; }

private:
    friend class PredictorStepper;
    // Past codes [B, P] -> embeddings [B, P, Df].
    torch::Tensor embed(const torch::Tensor& past);
    // Every code's embedding [K, Df], and the output layer as one over all K codes.
    torch::Tensor tokenTable();
    torch::Tensor headWeight();  // [K, Df]
    torch::Tensor headBias();    // [K]

    PredictorConfig m_config;
    int64_t m_faceCodes = 0;
    SpeakerEncoder m_speaker{nullptr};
    torch::nn::Embedding m_tokens{nullptr};
    torch::nn::Embedding m_faceTokens{nullptr};  // factored codes only
    torch::nn::Linear m_faceHead{nullptr};
    torch::nn::Linear m_pastMotion{nullptr};
    torch::Tensor m_position;  // [2P+1, Df]
    Transformer m_fusion{nullptr};
    torch::nn::LayerNorm m_norm{nullptr};
    torch::nn::Linear m_head{nullptr};
};
TORCH_MODULE(Predictor);

// The Generator's per-window step: PredictorImpl::forward in eval mode for one window at a time
// (token predictors only, not NoVQ), computed with fewer and cheaper operations but the same
// mathematics (equal up to float rounding):
// - layer 0's input rows and their fused Q/K/V projections are precomputed for every
//   (past position, code) pair, for masked positions and for the null speaker; a window's
//   speaker rows are precomputed and projected by its step (5 rows: cheaper than keeping the
//   projections of a long clip);
// - Q/K/V of each later layer are one fused matrix product;
// - the last layer computes attention, FFN and the head for the predicted token only;
// - a step is a few small products (oneDNN) and plain loops over preallocated buffers, with no
//   tensor operations: at 2P+1 = 9 rows, per-operation dispatch cost more than the arithmetic;
// - a guided step's two sequences (the speaker's, the null speaker's) run on two threads when
//   the caller's OpenMP setting allows two, each single-threaded on its own buffers: the same
//   bits either way.
// It keeps the predictor's weights (fused ones copied): rebuild it if they change. A step runs
// on the stepper's own buffers: one stepper serves one thread at a time.
class PredictorStepper {
public:
    // `firstWindow`: the first window this stepper will hold (a stepper for the rest of a clip
    // starts where the clip's own stepper ends).
    explicit PredictorStepper(PredictorImpl& predictor, int64_t firstWindow = 0);
    // speaker [W, P+1, Df]: the clip's speaker tokens (SpeakerEncoder output, one row per window).
    // Replaces any speaker set before; the same as appendSpeaker on an empty stepper.
    void setSpeaker(const torch::Tensor& speaker);
    // Adds the speaker tokens of the next windows as one block (windows() grows by W). A window's
    // layer-0 rows are computed with its block: the same blocks give the same bits, however the
    // clip was split into calls.
    void appendSpeaker(const torch::Tensor& speaker);
    // Moves `other`'s blocks after this stepper's (both built from the same predictor, `other`
    // starting at this one's windows()): a stepper that encoded the rest of a clip hands its
    // windows over without recomputing them.
    void appendBlocksOf(PredictorStepper&& other);
    int64_t firstWindow() const { return m_first; }
    // One past the last window held.
    int64_t windows() const { return m_windows; }
    // Logits [K] for window `window` (firstWindow() <= window < windows()); pastCodes[j] is the
    // code of past position j (window - P + j), or -1 when that position is masked (before the clip
    // start or not yet derived).
    torch::Tensor logits(int64_t window, const int64_t* pastCodes);
    // [2, K]: row 0 as logits(window, pastCodes), row 1 the same past with the null speaker
    // (classifier-free guidance), computed together: the products of both run as one.
    torch::Tensor guidedLogits(int64_t window, const int64_t* pastCodes);
    // Factored codes (a predictor built with F > 0 face codes): the logits' two parts, [H + F]
    // (the H = K / F head logits, then the F face logits; code h * F + f's logit is their sum) or,
    // guided, [2, H + F] as guidedLogits. A step computes H + F outputs instead of K. Empty
    // (undefined) for a single codebook.
    torch::Tensor logitParts(int64_t window, const int64_t* pastCodes);
    torch::Tensor guidedLogitParts(int64_t window, const int64_t* pastCodes);
    // H + F for factored codes, 0 for a single codebook.
    int64_t partCount() const { return m_parts; }

private:
    using Layer = LayerWeights;
    // Layer-0 input rows [N, D] and their fused Q/K/V projections [N, 3D] for a run of windows,
    // P+1 rows per window. A clip's blocks keep the rows only (a step projects its window's
    // rows); the listener and null-speaker blocks keep both (undefined without layers).
    struct Block {
        int64_t firstWindow = 0, windows = 0;
        torch::Tensor rows, qkv;
    };
    Block makeBlock(const torch::Tensor& speaker, int64_t firstWindow) const;
    // Work buffers for one sequence of 2P+1 rows (a step is a few small products: no tensors,
    // no allocations). A guided step runs its two sequences on buffers of their own, on two
    // threads where the caller allows two.
    struct Work {
        std::vector<float> x, n, y, qkv, ff;  // [2P+1, D|D|D|3D|FFN]
        std::vector<float> probs;             // [2P+1] one head's attention weights
    };
    // One pre-LN layer over the 2P+1 rows of w.x, in place; layer 0's Q/K/V rows are already
    // in w.qkv (`qkvReady`). With `lastOnly`, computes the last row only, into w.x's row 0.
    void layer(const Layer& l, bool qkvReady, bool lastOnly, Work& w) const;
    // Sequence `sq` of a step (0: the window's speaker, 1: the null speaker) into out[K].
    // With `parts`, the H + F part logits instead of the K logits.
    void runSequence(int64_t window, const int64_t* pastCodes, int64_t sq, Work& w, float* out,
                     bool parts) const;
    torch::Tensor run(int64_t window, const int64_t* pastCodes, bool withNull, bool parts);

    int64_t m_past = 4, m_codes = 0, m_dim = 0, m_heads = 1, m_first = 0, m_windows = 0, m_ffn = 0;
    double m_normEps = 1e-5;
    std::vector<Layer> m_layers;
    torch::Tensor m_position;                // [2P+1, D]
    torch::Tensor m_normWeight, m_normBias;  // final LayerNorm
    torch::Tensor m_headWeight, m_headBias;  // [K, D], [K]
    int64_t m_parts = 0;                     // H + F (factored codes), else 0
    torch::Tensor m_partWeight, m_partBias;  // [H + F, D], [H + F]: head rows, then face rows
    // Layer-0 rows: P * (K + 1) listener rows (position j, code c; c = K: masked), the null
    // speaker's P + 1 rows (zero features, position only), then each block of windows.
    Block m_listener, m_null;
    std::vector<Block> m_blocks;
    Work m_work[2];  // the speaker's sequence and the null speaker's
};

}  // namespace ls::nn
