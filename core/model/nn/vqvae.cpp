#include "core/model/nn/vqvae.h"

namespace ls::nn {

namespace F = torch::nn::functional;

namespace {
// [B, C, T] -> [B, C, 2T], each step repeated (repeat_interleave(2, 2) as a view + one copy,
// whose gradient is a plain sum instead of an index_add).
torch::Tensor repeatTwice(const torch::Tensor& x) {
    return x.unsqueeze(3)
        .expand({x.size(0), x.size(1), x.size(2), 2})
        .reshape({x.size(0), x.size(1), 2 * x.size(2)});
}
}  // namespace

MotionEncoderImpl::MotionEncoderImpl(const VqVaeConfig& c) {
    m_down = register_module("down", ConvBlock(kMotionChannels, c.hidden, 2, true));
    m_conv1 = register_module("conv1", ConvBlock(c.hidden, c.hidden, 1, true));
    m_conv2 = register_module("conv2", ConvBlock(c.hidden, c.hidden, 1, true));
    m_in = register_module("in", torch::nn::Linear(c.hidden, c.hidden));
    m_position = register_parameter("position", torch::randn({c.tokensPerSpan(), c.hidden}) * 0.02);
    m_transformer = register_module("transformer", Transformer(c.layers, c.hidden, c.heads, c.ffn));
    if (c.codeDim != c.hidden)
        m_out = register_module("out", torch::nn::Linear(c.hidden, c.codeDim));
}

torch::Tensor MotionEncoderImpl::forward(const torch::Tensor& motion) {
    torch::Tensor x = motion.transpose(1, 2);                   // [B, 56, T]
    x = m_down(x);                                              // [B, H, T/2]
    x = F::max_pool1d(m_conv1(x), F::MaxPool1dFuncOptions(2));  // [B, H, T/4]
    x = F::max_pool1d(m_conv2(x), F::MaxPool1dFuncOptions(2));  // [B, H, T/8]
    // Contiguous first: libtorch 1.13's matmul runs a linear on a transposed view that needs a
    // gradient as a batched product against the expanded weight (slow forward and backward).
    x = dense(m_in, x.transpose(1, 2).contiguous());  // [B, N, H]
    x = m_transformer(x + m_position.slice(0, 0, x.size(1)));
    return m_out ? dense(m_out, x) : x;  // [B, N, codeDim]
}

MotionDecoderImpl::MotionDecoderImpl(const VqVaeConfig& c) {
    m_up = register_module(
        "up", torch::nn::ConvTranspose1d(torch::nn::ConvTranspose1dOptions(c.codeDim, c.hidden, 5)
                                             .stride(2)
                                             .padding(2)
                                             .output_padding(1)));
    m_upNorm = register_module("up_norm", torch::nn::BatchNorm1d(c.hidden));
    m_conv1 = register_module("conv1", ConvBlock(c.hidden, c.hidden, 1, true));
    m_conv2 = register_module("conv2", ConvBlock(c.hidden, c.hidden, 1, true));
    m_in = register_module("in", torch::nn::Linear(c.hidden, c.hidden));
    m_position = register_parameter("position", torch::randn({c.spanFrames, c.hidden}) * 0.02);
    m_transformer = register_module("transformer", Transformer(c.layers, c.hidden, c.heads, c.ffn));
    m_out = register_module("out",
                            torch::nn::Conv1d(torch::nn::Conv1dOptions(c.hidden, kMotionChannels, 5)
                                                  .padding(2)
                                                  .padding_mode(torch::kReplicate)));
}

torch::Tensor MotionDecoderImpl::upsample(const torch::Tensor& codes) {
    torch::Tensor x = codes.transpose(1, 2);  // [B, d, N]
    x = batchNorm(
        m_upNorm,
        F::leaky_relu(m_up(x), F::LeakyReLUFuncOptions().negative_slope(0.2)));  // [B, H, 2N]
    x = repeatTwice(m_conv1(x));                                                 // [B, H, 4N]
    x = repeatTwice(m_conv2(x));                                                 // [B, H, 8N]
    x = dense(m_in, x.transpose(1, 2).contiguous());  // [B, 8N, H] (contiguous: see the encoder)
    const int64_t frames = x.size(1);
    // Spans longer than the trained length reuse the position table cyclically.
    torch::Tensor position = m_position;
    if (frames > position.size(0))
        position = position.repeat({(frames + position.size(0) - 1) / position.size(0), 1});
    return x + position.slice(0, 0, frames);
}

torch::Tensor MotionDecoderImpl::toMotion(const torch::Tensor& x) {
    return m_out(x.transpose(1, 2)).transpose(1, 2);  // [B, 8N, H] -> [B, 8N, 56]
}

torch::Tensor MotionDecoderImpl::forward(const torch::Tensor& codes,
                                         const TransformerRunner* runner) {
    if (!runner)
        return toMotion(m_transformer(upsample(codes)));
    // One span at a time around the runner too: libtorch's convolutions round a sample
    // differently by batch size.
    const int64_t batch = codes.size(0);
    std::vector<torch::Tensor> parts;
    for (int64_t b = 0; b < batch; ++b)
        parts.push_back(upsample(codes.narrow(0, b, 1)));
    const torch::Tensor x = runner->forward(torch::cat(parts, 0));
    for (int64_t b = 0; b < batch; ++b)
        parts[size_t(b)] = toMotion(x.narrow(0, b, 1));
    return torch::cat(parts, 0);
}

QuantizerImpl::QuantizerImpl(int64_t codes, int64_t dim, double commitment)
    : m_commitment(commitment) {
    m_codebook = register_parameter("codebook",
                                    torch::empty({codes, dim}).uniform_(-1.0 / codes, 1.0 / codes));
}

torch::Tensor QuantizerImpl::nearest(const torch::Tensor& z) {
    torch::NoGradGuard noGrad;  // an argmin: no gradient flows through it
    const torch::Tensor flat = z.reshape({-1, z.size(-1)});  // [BN, d]
    const torch::Tensor distances = flat.pow(2).sum(1, true) - 2 * dense(flat, m_codebook) +
                                    m_codebook.pow(2).sum(1).unsqueeze(0);  // [BN, K]
    return distances.argmin(1).view({z.size(0), z.size(1)});
}

torch::Tensor QuantizerImpl::lookup(const torch::Tensor& indices) {
    return F::embedding(indices, m_codebook);  // [B, N, d]
}

Quantized QuantizerImpl::forward(const torch::Tensor& z) {
    Quantized out;
    out.indices = nearest(z.detach());
    const torch::Tensor q = lookup(out.indices);
    out.loss = m_commitment * (z - q.detach()).pow(2).mean() + (q - z.detach()).pow(2).mean();
    out.codes = z + (q - z).detach();  // straight-through estimator
    return out;
}

int QuantizerImpl::restartDeadCodes(const torch::Tensor& usage, const torch::Tensor& latents) {
    torch::NoGradGuard noGrad;
    const torch::Tensor dead = (usage == 0).nonzero().flatten();
    const int64_t n = dead.numel();
    if (n == 0 || latents.size(0) == 0)
        return 0;
    const torch::Tensor pick = torch::randint(latents.size(0), {n}, torch::kLong);
    const torch::Tensor fresh =
        latents.index_select(0, pick) + 0.01 * torch::randn({n, latents.size(1)});
    m_codebook.index_copy_(0, dead, fresh);
    return int(n);
}

VqVaeImpl::VqVaeImpl(const VqVaeConfig& config) : m_config(config) {
    const int64_t face = config.faceCodes > 0 ? config.faceCodes : 1;
    m_encoder = register_module("encoder", MotionEncoder(config));
    m_quantizer = register_module(
        "quantizer", Quantizer(config.codebookSize / face, config.codeDim, config.commitment));
    m_decoder = register_module("decoder", MotionDecoder(config));
    if (factored()) {
        m_faceEncoder = register_module("face_encoder", MotionEncoder(config));
        m_faceQuantizer = register_module(
            "face_quantizer", Quantizer(config.faceCodes, config.codeDim, config.commitment));
        m_faceDecoder = register_module("face_decoder", MotionDecoder(config));
    }
}

namespace {
// A factored VQ-VAE's motion: the expression and the jaw from the face's decoder, the head
// rotation from the head's.
torch::Tensor joinHeadAndFace(const torch::Tensor& head, const torch::Tensor& face) {
    return torch::cat({face.slice(2, 0, kRotationOffset),
                       head.slice(2, kRotationOffset, kJawOffset), face.slice(2, kJawOffset)},
                      2);
}
}  // namespace

VqOutput VqVaeImpl::forward(const torch::Tensor& motion) {
    const torch::Tensor z = m_encoder(motion);
    const Quantized q = m_quantizer(z);
    if (!factored())
        return VqOutput{m_decoder(q.codes), q.indices, q.loss, z};
    const torch::Tensor zf = m_faceEncoder(motion);
    const Quantized qf = m_faceQuantizer(zf);
    return VqOutput{joinHeadAndFace(m_decoder(q.codes), m_faceDecoder(qf.codes)),
                    q.indices * m_config.faceCodes + qf.indices, q.loss + qf.loss,
                    torch::cat({z, zf}, 2)};
}

torch::Tensor VqVaeImpl::encodeIndices(const torch::Tensor& motion) {
    const torch::Tensor head = m_quantizer->nearest(m_encoder(motion));
    if (!factored())
        return head;
    return head * m_config.faceCodes + m_faceQuantizer->nearest(m_faceEncoder(motion));
}

torch::Tensor VqVaeImpl::decodeIndices(const torch::Tensor& indices,
                                       const VqDecoderRunners* runners) {
    const TransformerRunner* head = runners ? runners->head.get() : nullptr;
    if (!factored())
        return m_decoder(m_quantizer->lookup(indices), head);
    const int64_t k = m_config.faceCodes;
    const TransformerRunner* face = runners ? runners->face.get() : nullptr;
    return joinHeadAndFace(m_decoder(m_quantizer->lookup(indices.div(k, "floor")), head),
                           m_faceDecoder(m_faceQuantizer->lookup(indices.remainder(k)), face));
}

VqDecoderRunners VqVaeImpl::makeDecoderRunners() {
    VqDecoderRunners r;
    r.head = std::make_unique<TransformerRunner>(m_decoder->transformer());
    if (factored())
        r.face = std::make_unique<TransformerRunner>(m_faceDecoder->transformer());
    return r;
}

torch::Tensor VqVaeImpl::codeVectors() const {
    const torch::Tensor head = m_quantizer->codebook().detach();
    if (!factored())
        return head;
    const int64_t kh = head.size(0), kf = m_config.faceCodes, d = head.size(1);
    const torch::Tensor face = m_faceQuantizer->codebook().detach();
    return torch::cat(
               {head.unsqueeze(1).expand({kh, kf, d}), face.unsqueeze(0).expand({kh, kf, d})}, 2)
        .reshape({kh * kf, 2 * d});
}

int VqVaeImpl::restartDeadCodes(const torch::Tensor& usage, const torch::Tensor& latents) {
    if (!factored())
        return m_quantizer->restartDeadCodes(usage, latents);
    const int64_t kf = m_config.faceCodes, d = m_config.codeDim;
    const torch::Tensor perPair = usage.view({-1, kf});
    return m_quantizer->restartDeadCodes(perPair.sum(1), latents.narrow(1, 0, d).contiguous()) +
           m_faceQuantizer->restartDeadCodes(perPair.sum(0), latents.narrow(1, d, d).contiguous());
}

namespace {
// The sum of the expression, rotation and jaw groups' means of a [B, T, 56] error.
torch::Tensor groupMeans(const torch::Tensor& error) {
    return error.slice(2, 0, 50).mean() + error.slice(2, 50, 53).mean() +
           error.slice(2, 53, 56).mean();
}
}  // namespace

torch::Tensor motionL1Loss(const torch::Tensor& prediction, const torch::Tensor& target,
                           const torch::Tensor& weights) {
    torch::Tensor diff = (prediction - target).abs();
    if (weights.defined())
        diff = diff * weights;
    return groupMeans(diff);
}

torch::Tensor motionL2Loss(const torch::Tensor& prediction, const torch::Tensor& target,
                           const torch::Tensor& weights) {
    torch::Tensor diff = prediction - target;
    if (weights.defined())
        diff = diff * weights;
    return groupMeans(diff.pow(2));
}

torch::Tensor vqTrainingLoss(const VqVaeConfig& config, const VqOutput& out,
                             const torch::Tensor& target, const torch::Tensor& weights) {
    const auto reconstruction = [&](const torch::Tensor& prediction, const torch::Tensor& truth) {
        torch::Tensor loss = motionL1Loss(prediction, truth, weights);
        if (config.l2Weight > 0)
            loss = loss + config.l2Weight * motionL2Loss(prediction, truth, weights);
        return loss;
    };
    torch::Tensor loss = reconstruction(out.reconstruction, target) + out.quantLoss;
    if (config.velocityWeight > 0) {
        const auto velocity = [](const torch::Tensor& x) {
            const int64_t t = x.size(1);
            return x.narrow(1, 1, t - 1) - x.narrow(1, 0, t - 1);
        };
        loss = loss + config.velocityWeight *
                          reconstruction(velocity(out.reconstruction), velocity(target));
    }
    return loss;
}

torch::Tensor rawScaleWeights(const Eigen::VectorXf& std) {
    torch::Tensor w = torch::ones({kMotionChannels});
    const int groups[][2] = {{0, 50}, {50, 53}, {53, 56}};
    for (const auto& g : groups) {
        double mean = 0;
        for (int d = g[0]; d < g[1]; ++d)
            mean += std[d];
        mean /= (g[1] - g[0]);
        for (int d = g[0]; d < g[1]; ++d)
            w[d] = mean > 0 ? std[d] / mean : 1.0;
    }
    return w;
}

torch::Tensor vqLossWeights(const VqVaeConfig& config, const Eigen::VectorXf& std) {
    if (!config.rawScaleLoss && config.rotationWeight == 1.0 && config.expressionWeight == 1.0)
        return {};
    torch::Tensor w = config.rawScaleLoss ? rawScaleWeights(std) : torch::ones({kMotionChannels});
    w.slice(0, 0, 50).mul_(config.expressionWeight);
    w.slice(0, 50, 53).mul_(config.rotationWeight);
    return w;
}

}  // namespace ls::nn
