#include "core/model/nn/layers.h"

#include <ATen/Parallel.h>
#include <cblas.h>

#include <cmath>

namespace ls::nn {

namespace F = torch::nn::functional;

namespace {

// C[n] = op(A[n]) x op(B[n]) for n in [0, count): row-major, contiguous matrices; op(A) is
// rows x depth, op(B) depth x cols.
void gemmBatch(bool transA, bool transB, int64_t count, int64_t rows, int64_t cols, int64_t depth,
               const float* a, const float* b, float* c) {
    const int64_t aSize = rows * depth, bSize = depth * cols, cSize = rows * cols;
    const int lda = int(transA ? rows : depth), ldb = int(transB ? depth : cols);
    // Enough work per chunk that splitting it between threads pays (inside, OpenBLAS sees the
    // parallel region and runs single-threaded).
    const int64_t grain =
        std::max<int64_t>(1, (int64_t(1) << 16) / std::max<int64_t>(1, cSize * depth));
    at::parallel_for(0, count, grain, [&](int64_t begin, int64_t end) {
        for (int64_t n = begin; n < end; ++n)
            cblas_sgemm(CblasRowMajor, transA ? CblasTrans : CblasNoTrans,
                        transB ? CblasTrans : CblasNoTrans, int(rows), int(cols), int(depth), 1.0f,
                        a + n * aSize, lda, b + n * bSize, ldb, 0.0f, c + n * cSize, int(cols));
    });
}

torch::Tensor gemmBatch(bool transA, bool transB, const torch::Tensor& a, const torch::Tensor& b) {
    const int64_t count = a.size(0);
    const int64_t rows = transA ? a.size(2) : a.size(1), depth = transA ? a.size(1) : a.size(2);
    const int64_t cols = transB ? b.size(1) : b.size(2);
    torch::Tensor c = torch::empty({count, rows, cols}, a.options());
    gemmBatch(transA, transB, count, rows, cols, depth, a.data_ptr<float>(), b.data_ptr<float>(),
              c.data_ptr<float>());
    return c;
}

class BatchedMatmul : public torch::autograd::Function<BatchedMatmul> {
public:
    static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& a0,
                                 const torch::Tensor& b0, bool transposeB) {
        const torch::Tensor a = a0.contiguous(), b = b0.contiguous();
        ctx->save_for_backward({a, b});
        ctx->saved_data["transpose_b"] = transposeB;
        return gemmBatch(false, transposeB, a, b);
    }

    static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::tensor_list grads) {
        const auto saved = ctx->get_saved_variables();
        const torch::Tensor &a = saved[0], &b = saved[1];
        const bool transposeB = ctx->saved_data["transpose_b"].toBool();
        const torch::Tensor g = grads[0].contiguous();  // [N, M, P]
        torch::Tensor gradA, gradB;
        if (ctx->needs_input_grad(0))  // g x op(b)^T
            gradA = gemmBatch(false, !transposeB, g, b);
        if (ctx->needs_input_grad(1))  // a^T x g, or for b used transposed: g^T x a
            gradB = transposeB ? gemmBatch(true, false, g, a) : gemmBatch(true, false, a, g);
        return {gradA, gradB, torch::Tensor()};
    }
};

}  // namespace

torch::Tensor batchedMatmul(const torch::Tensor& a, const torch::Tensor& b, bool transposeB) {
    const bool direct = a.dim() == 3 && b.dim() == 3 && a.scalar_type() == torch::kFloat &&
                        b.scalar_type() == torch::kFloat && a.device().is_cpu() &&
                        b.device().is_cpu() && a.size(0) == b.size(0) &&
                        a.size(2) == (transposeB ? b.size(2) : b.size(1)) && a.numel() > 0 &&
                        b.numel() > 0;
    if (!direct)
        return torch::matmul(a, transposeB ? b.transpose(-2, -1) : b);
    return BatchedMatmul::apply(a, b, transposeB);
}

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
    // Batched over (B, H): [BH, Tq, Dh] x [BH, Tk, Dh]^T.
    torch::Tensor scores =
        batchedMatmul(q.reshape({b * m_heads, tq, dh}), k.reshape({b * m_heads, tk, dh}), true)
            .view({b, m_heads, tq, tk}) /
        std::sqrt(double(dh));
    if (keyMask.defined())
        scores = scores.masked_fill(keyMask.view({b, 1, 1, tk}), -1e9);
    const torch::Tensor weights = torch::softmax(scores, -1).view({b * m_heads, tq, tk});
    const torch::Tensor attended =
        batchedMatmul(weights, v.reshape({b * m_heads, tk, dh}), false).view({b, m_heads, tq, dh});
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
