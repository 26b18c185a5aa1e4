#pragma once

#include <torch/torch.h>

#include "core/model/modelconfig.h"
#include "core/model/nn/layers.h"
#include "core/types/sizes.h"

namespace ls::nn {

inline constexpr int64_t kMotionChannels = kMotionDims;

// Motion -> one latent vector per 8-frame window.
class MotionEncoderImpl : public torch::nn::Module {
public:
    explicit MotionEncoderImpl(const VqVaeConfig& config);
    torch::Tensor forward(const torch::Tensor& motion);  // [B, T, 56] -> [B, T/8, codeDim]

private:
    ConvBlock m_down{nullptr}, m_conv1{nullptr}, m_conv2{nullptr};
    torch::nn::Linear m_in{nullptr}, m_out{nullptr};
    torch::Tensor m_position;  // [tokens, hidden]
    Transformer m_transformer{nullptr};
};
TORCH_MODULE(MotionEncoder);

// Latent windows -> motion.
class MotionDecoderImpl : public torch::nn::Module {
public:
    explicit MotionDecoderImpl(const VqVaeConfig& config);
    // [B, N, codeDim] -> [B, 8N, 56]. With `runner` (inference only: a TransformerRunner of
    // transformer()), the transformer stack runs through it, and each sample's result is the
    // same, bit for bit, whatever else is in its batch.
    torch::Tensor forward(const torch::Tensor& codes, const TransformerRunner* runner = nullptr);
    TransformerImpl& transformer() { return *m_transformer; }

private:
    torch::Tensor upsample(const torch::Tensor& codes);  // -> [B, 8N, H], positions added
    torch::Tensor toMotion(const torch::Tensor& x);      // [B, 8N, H] -> [B, 8N, 56]

    torch::nn::ConvTranspose1d m_up{nullptr};
    torch::nn::BatchNorm1d m_upNorm{nullptr};
    ConvBlock m_conv1{nullptr}, m_conv2{nullptr};
    torch::nn::Linear m_in{nullptr};
    torch::Tensor m_position;  // [frames, hidden]
    Transformer m_transformer{nullptr};
    torch::nn::Conv1d m_out{nullptr};
};
TORCH_MODULE(MotionDecoder);

struct Quantized {
    torch::Tensor codes;    // [B, N, d] straight-through quantised vectors
    torch::Tensor indices;  // [B, N] int64
    torch::Tensor loss;     // scalar: commitment * |z - sg(q)|^2 + |q - sg(z)|^2
};

// Nearest-neighbour codebook over one vector per time step (not, as the reference code does,
// over channel slices flattened across time steps).
class QuantizerImpl : public torch::nn::Module {
public:
    QuantizerImpl(int64_t codes, int64_t dim, double commitment);
    Quantized forward(const torch::Tensor& z);                    // z [B, N, d]
    torch::Tensor lookup(const torch::Tensor& indices);           // [B, N] -> [B, N, d]
    torch::Tensor nearest(const torch::Tensor& z);                // [B, N, d] -> [B, N]
    const torch::Tensor& codebook() const { return m_codebook; }  // [K, d]
    // Moves the codes whose `usage` count is zero onto randomly chosen latents of `latents`
    // [M, d] (our fix for codebook collapse; the reference has none). Returns how many moved.
    int restartDeadCodes(const torch::Tensor& usage, const torch::Tensor& latents);

private:
    torch::Tensor m_codebook;
    double m_commitment;
};
TORCH_MODULE(Quantizer);

struct VqOutput {
    torch::Tensor reconstruction;  // [B, T, 56]
    torch::Tensor indices;         // [B, T/8]
    torch::Tensor quantLoss;       // scalar
    // [B, T/8, d] encoder outputs before quantisation; a factored VQ-VAE's are the head's and
    // the face's side by side, [B, T/8, 2d].
    torch::Tensor latents;
};

// TransformerRunners of a VQ-VAE's decoders (inference only): the head's (or the only one's)
// and, for a factored VQ-VAE, the face's.
struct VqDecoderRunners {
    std::unique_ptr<TransformerRunner> head, face;
};

// One codebook over whole windows, or (config.faceCodes > 0: factored) two VQ-VAEs side by side:
// the head's, whose decoder gives the head rotation, and the face's, whose decoder gives the
// expression and the jaw, each with its own codebook. A factored window's code is
// head * faceCodes + face, so everything past the VQ-VAE sees one code per window, as before.
class VqVaeImpl : public torch::nn::Module {
public:
    explicit VqVaeImpl(const VqVaeConfig& config);
    VqOutput forward(const torch::Tensor& motion);             // [B, T, 56], T = spanFrames
    torch::Tensor encodeIndices(const torch::Tensor& motion);  // [B, T, 56] -> [B, T/8]
    // [B, N] -> [B, 8N, 56]; `runners` (from makeDecoderRunners) as for
    // MotionDecoderImpl::forward.
    torch::Tensor decodeIndices(const torch::Tensor& indices,
                                const VqDecoderRunners* runners = nullptr);
    VqDecoderRunners makeDecoderRunners();
    // The code vectors [K, d] (factored: the head's and the face's side by side, [K, 2d]).
    torch::Tensor codeVectors() const;
    // Moves the codes whose `usage` [K] count is zero onto random rows of `latents` (as
    // VqOutput::latents, flattened to rows); a factored VQ-VAE counts each codebook's codes over
    // the other's. Returns how many codes moved.
    int restartDeadCodes(const torch::Tensor& usage, const torch::Tensor& latents);
    bool factored() const { return m_config.faceCodes > 0; }
    const VqVaeConfig& config() const { return m_config; }

private:
    VqVaeConfig m_config;
    MotionEncoder m_encoder{nullptr};
    Quantizer m_quantizer{nullptr};
    MotionDecoder m_decoder{nullptr};
    MotionEncoder m_faceEncoder{nullptr};  // factored only
    Quantizer m_faceQuantizer{nullptr};
    MotionDecoder m_faceDecoder{nullptr};
};
TORCH_MODULE(VqVae);

// The reference's reconstruction loss: L1 of expression, rotation and jaw, each averaged
// separately, summed. Inputs [B, T, 56]. `weights` [56] (optional) scales each column's error.
torch::Tensor motionL1Loss(const torch::Tensor& prediction, const torch::Tensor& target,
                           const torch::Tensor& weights = {});

// The same groups with the squared error (weights scale the error before squaring).
torch::Tensor motionL2Loss(const torch::Tensor& prediction, const torch::Tensor& target,
                           const torch::Tensor& weights = {});

// Stage 1's training loss for `config`: the L1 above, plus l2Weight x the squared error when
// set, the same on frame-to-frame differences x velocityWeight when set, plus the quantiser's
// loss; `weights` as for motionL1Loss (rawScaleWeights or none).
torch::Tensor vqTrainingLoss(const VqVaeConfig& config, const VqOutput& out,
                             const torch::Tensor& target, const torch::Tensor& weights);

// Column weights that make a normalised-space error count as in raw units, rescaled so that each
// group (expression, rotation, jaw) averages 1: w_d = std_d / mean(std over d's group).
torch::Tensor rawScaleWeights(const Eigen::VectorXf& std);

// The column weights stage 1 trains with: rawScaleWeights(std) when config.rawScaleLoss (else
// ones), the expression columns times config.expressionWeight and the rotation columns times
// config.rotationWeight; undefined when all would be 1.
torch::Tensor vqLossWeights(const VqVaeConfig& config, const Eigen::VectorXf& std);

}  // namespace ls::nn
