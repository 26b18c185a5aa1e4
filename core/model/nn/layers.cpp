#include "core/model/nn/layers.h"

#include <cmath>

namespace ls::nn {

namespace F = torch::nn::functional;

AttentionImpl::AttentionImpl(int64_t dim, int64_t heads) : m_heads(heads) {
    m_q = register_module("q", torch::nn::Linear(dim, dim));
    m_k = register_module("k", torch::nn::Linear(dim, dim));
    m_v = register_module("v", torch::nn::Linear(dim, dim));
    m_out = register_module("out", torch::nn::Linear(dim, dim));
}

torch::Tensor AttentionImpl::forward(const torch::Tensor& query, const torch::Tensor& context,
                                     const torch::Tensor& keyMask) {
    const int64_t b = query.size(0), tq = query.size(1), tk = context.size(1), d = query.size(2);
    const int64_t dh = d / m_heads;
    auto split = [&](const torch::Tensor& x, int64_t t) {
        return x.view({b, t, m_heads, dh}).transpose(1, 2);  // [B, H, T, Dh]
    };
    torch::Tensor q, k, v;
    if (is_training() && query.is_same(context)) {
        // Self-attention in training: one product with the three weights stacked (fewer, larger
        // matrix products forward and backward; the same values).
        const std::vector<torch::Tensor> qkv =
            F::linear(query, torch::cat({m_q->weight, m_k->weight, m_v->weight}, 0),
                      torch::cat({m_q->bias, m_k->bias, m_v->bias}, 0))
                .chunk(3, -1);
        q = split(qkv[0], tq);
        k = split(qkv[1], tk);
        v = split(qkv[2], tk);
    } else {
        q = split(m_q(query), tq);
        k = split(m_k(context), tk);
        v = split(m_v(context), tk);
    }
    torch::Tensor scores =
        torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(double(dh));  // [B,H,Tq,Tk]
    if (keyMask.defined())
        scores = scores.masked_fill(keyMask.view({b, 1, 1, tk}), -1e9);
    const torch::Tensor attended = torch::matmul(torch::softmax(scores, -1), v);  // [B,H,Tq,Dh]
    return m_out(attended.transpose(1, 2).reshape({b, tq, d}));
}

TransformerLayerImpl::TransformerLayerImpl(int64_t dim, int64_t heads, int64_t ffn, double dropout)
    : m_dropout(dropout) {
    m_norm1 = register_module("norm1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
    m_attention = register_module("attention", Attention(dim, heads));
    m_norm2 = register_module("norm2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
    m_ff1 = register_module("ff1", torch::nn::Linear(dim, ffn));
    m_ff2 = register_module("ff2", torch::nn::Linear(ffn, dim));
}

torch::Tensor TransformerLayerImpl::forward(const torch::Tensor& x, const torch::Tensor& keyMask) {
    const torch::Tensor h = m_norm1(x);
    const bool drop = m_dropout > 0 && is_training();
    torch::Tensor a = m_attention(h, h, keyMask);
    if (drop)
        a = torch::dropout(a, m_dropout, true);
    torch::Tensor y = x + a;
    torch::Tensor f = m_ff2(F::gelu(m_ff1(m_norm2(y))));
    if (drop)
        f = torch::dropout(f, m_dropout, true);
    return y + f;
}

CrossModalLayerImpl::CrossModalLayerImpl(int64_t dim, int64_t heads, int64_t ffn) {
    m_normQuery =
        register_module("norm_query", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
    m_normContext =
        register_module("norm_context", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
    m_attention = register_module("attention", Attention(dim, heads));
    m_normFf = register_module("norm_ff", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
    m_ff1 = register_module("ff1", torch::nn::Linear(dim, ffn));
    m_ff2 = register_module("ff2", torch::nn::Linear(ffn, dim));
}

torch::Tensor CrossModalLayerImpl::forward(const torch::Tensor& query, const torch::Tensor& x) {
    torch::Tensor y = x + m_attention(m_normQuery(query), m_normContext(x));
    return y + m_ff2(F::gelu(m_ff1(m_normFf(y))));
}

TransformerImpl::TransformerImpl(int64_t layers, int64_t dim, int64_t heads, int64_t ffn,
                                 double dropout) {
    m_layers = register_module("layers", torch::nn::ModuleList());
    for (int64_t i = 0; i < layers; ++i)
        m_layers->push_back(TransformerLayer(dim, heads, ffn, dropout));
}

torch::Tensor TransformerImpl::forward(torch::Tensor x, const torch::Tensor& keyMask) {
    for (const auto& layer : *m_layers)
        x = layer->as<TransformerLayer>()->forward(x, keyMask);
    return x;
}

ConvBlockImpl::ConvBlockImpl(int64_t in, int64_t out, int64_t stride, bool replicatePad) {
    auto options = torch::nn::Conv1dOptions(in, out, 5).stride(stride).padding(2);
    if (replicatePad)
        options.padding_mode(torch::kReplicate);
    m_conv = register_module("conv", torch::nn::Conv1d(options));
    m_norm = register_module("norm", torch::nn::BatchNorm1d(out));
}

torch::Tensor ConvBlockImpl::forward(const torch::Tensor& x) {
    return m_norm(F::leaky_relu(m_conv(x), F::LeakyReLUFuncOptions().negative_slope(0.2)));
}

int64_t parameterCount(const torch::nn::Module& module) {
    int64_t n = 0;
    for (const auto& p : module.parameters())
        n += p.numel();
    return n;
}

}  // namespace ls::nn
