#include "core/model/nn/layers.h"

#include <ATen/Parallel.h>
#include <omp.h>
#include <oneapi/dnnl/dnnl.h>

#include <cmath>

#include "core/base/rng.h"

namespace ls::nn {

namespace F = torch::nn::functional;

namespace {

// C[n] = op(A[n]) x op(B[n]) for n in [0, count): row-major, contiguous matrices; op(A) is
// rows x depth, op(B) depth x cols.
void gemmBatch(bool transA, bool transB, int64_t count, int64_t rows, int64_t cols, int64_t depth,
               const float* a, const float* b, float* c) {
    const int64_t aSize = rows * depth, bSize = depth * cols, cSize = rows * cols;
    const int64_t lda = transA ? rows : depth, ldb = transB ? depth : cols;
    // Enough work per chunk that splitting it between threads pays (inside the parallel region,
    // oneDNN runs single-threaded).
    const int64_t grain =
        std::max<int64_t>(1, (int64_t(1) << 16) / std::max<int64_t>(1, cSize * depth));
    at::parallel_for(0, count, grain, [&](int64_t begin, int64_t end) {
        for (int64_t n = begin; n < end; ++n)
            sgemm(transA, transB, rows, cols, depth, a + n * aSize, lda, b + n * bSize, ldb, 0.0f,
                  c + n * cSize, cols);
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

bool isDenseFloat(const torch::Tensor& t) {
    return t.defined() && t.scalar_type() == torch::kFloat && t.device().is_cpu() &&
           t.layout() == torch::kStrided;
}

// out [rows, out] = x [rows, in] W^T + bias; x, weight contiguous.
torch::Tensor denseForward(const torch::Tensor& x, const torch::Tensor& weight,
                           const torch::Tensor& bias) {
    const int64_t rows = x.size(0), in = x.size(1), out = weight.size(0);
    // A fresh result (with one row, expand().contiguous() would alias the bias itself).
    torch::Tensor y = torch::empty({rows, out}, x.options());
    if (bias.defined())
        y.copy_(bias.expand({rows, out}));
    if (rows > 0)
        sgemm(false, true, rows, out, in, x.data_ptr<float>(), in, weight.data_ptr<float>(), in,
              bias.defined() ? 1.0f : 0.0f, y.data_ptr<float>(), out);
    return y;
}

class Dense : public torch::autograd::Function<Dense> {
public:
    static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x,
                                 const torch::Tensor& weight, const torch::Tensor& bias) {
        ctx->save_for_backward({x, weight});
        ctx->saved_data["bias"] = bias.defined();
        return denseForward(x, weight, bias);
    }

    static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::tensor_list grads) {
        const auto saved = ctx->get_saved_variables();
        const torch::Tensor &x = saved[0], &weight = saved[1];
        const torch::Tensor g = grads[0].contiguous();  // [rows, out]
        const int64_t rows = x.size(0), in = x.size(1), out = weight.size(0);
        torch::Tensor gradX, gradWeight, gradBias;
        if (ctx->needs_input_grad(0)) {  // g W
            gradX = torch::empty({rows, in}, g.options());
            if (rows > 0)
                sgemm(false, false, rows, in, out, g.data_ptr<float>(), out,
                      weight.data_ptr<float>(), in, 0.0f, gradX.data_ptr<float>(), in);
        }
        if (ctx->needs_input_grad(1)) {  // g^T x
            // (an empty batch contributes nothing: zeros; otherwise the product overwrites it)
            gradWeight = rows > 0 ? torch::empty({out, in}, g.options())
                                  : torch::zeros({out, in}, g.options());
            if (rows > 0)
                sgemm(true, false, out, in, rows, g.data_ptr<float>(), out, x.data_ptr<float>(), in,
                      0.0f, gradWeight.data_ptr<float>(), in);
        }
        if (ctx->saved_data["bias"].toBool() && ctx->needs_input_grad(2))
            gradBias = g.sum(0);
        return {gradX, gradWeight, gradBias};
    }
};

// softmax(q k^T / sqrt(Dh)) v per head without gradients, reading the heads of q [B, Tq, D]
// and k, v [B, Tk, D] (contiguous) in place and writing them in place into [B, Tq, D]: the
// head split and merge of the autograd path are four copies per call, which in inference cost
// more than the products themselves.
torch::Tensor attendInPlace(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                            int64_t heads, const torch::Tensor& keyMask) {
    const int64_t b = q.size(0), tq = q.size(1), tk = k.size(1), d = q.size(2), dh = d / heads;
    const float scale = float(1.0 / std::sqrt(double(dh)));
    torch::Tensor scores = torch::empty({b, heads, tq, tk}, q.options());
    const float *qp = q.data_ptr<float>(), *kp = k.data_ptr<float>(), *vp = v.data_ptr<float>();
    float* sp = scores.data_ptr<float>();
    const int64_t grain =
        std::max<int64_t>(1, (int64_t(1) << 16) / std::max<int64_t>(1, tq * tk * dh));
    at::parallel_for(0, b * heads, grain, [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i) {
            const int64_t n = i / heads, h = i % heads;
            sgemm(false, true, tq, tk, dh, qp + n * tq * d + h * dh, d, kp + n * tk * d + h * dh, d,
                  0.0f, sp + i * tq * tk, tk);
        }
    });
    scores.mul_(scale);
    if (keyMask.defined())
        scores.masked_fill_(keyMask.view({b, 1, 1, tk}), -1e9);
    const torch::Tensor weights = torch::softmax(scores, -1);
    const float* wp = weights.data_ptr<float>();
    torch::Tensor out = torch::empty({b, tq, d}, q.options());
    float* op = out.data_ptr<float>();
    at::parallel_for(0, b * heads, grain, [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i) {
            const int64_t n = i / heads, h = i % heads;
            sgemm(false, false, tq, dh, tk, wp + i * tq * tk, tk, vp + n * tk * d + h * dh, d, 0.0f,
                  op + n * tq * d + h * dh, d);
        }
    });
    return out;
}

}  // namespace

void sgemm(bool transA, bool transB, int64_t m, int64_t n, int64_t k, const float* a, int64_t lda,
           const float* b, int64_t ldb, float beta, float* c, int64_t ldc, float alpha) {
    const dnnl_status_t status = dnnl_sgemm(transA ? 'T' : 'N', transB ? 'T' : 'N', m, n, k, alpha,
                                            a, lda, b, ldb, beta, c, ldc);
    TORCH_CHECK(status == dnnl_success, "oneDNN sgemm failed (status ", int(status), ") for ", m,
                " x ", k, " x ", n);
}

void fillRows(float* y, int64_t rows, int64_t n, int64_t ld, const float* bias) {
    for (int64_t r = 0; r < rows; ++r)
        std::copy(bias, bias + n, y + r * ld);
}

SingleThreaded::SingleThreaded() : m_threads(omp_get_max_threads()) {
    omp_set_num_threads(1);
}

SingleThreaded::~SingleThreaded() {
    omp_set_num_threads(m_threads);
}

torch::Tensor dense(const torch::Tensor& x, const torch::Tensor& weight,
                    const torch::Tensor& bias) {
    const bool direct = isDenseFloat(x) && isDenseFloat(weight) && weight.dim() == 2 &&
                        x.dim() >= 1 && x.size(-1) == weight.size(1) &&
                        (!bias.defined() ||
                         (isDenseFloat(bias) && bias.dim() == 1 && bias.size(0) == weight.size(0)));
    if (!direct)
        return F::linear(x, weight, bias);
    std::vector<int64_t> shape = x.sizes().vec();
    shape.back() = weight.size(0);
    const torch::Tensor x2 = x.reshape({-1, x.size(-1)}).contiguous();
    const torch::Tensor w = weight.contiguous();
    const bool grad =
        torch::GradMode::is_enabled() &&
        (x.requires_grad() || weight.requires_grad() || (bias.defined() && bias.requires_grad()));
    // (autograd functions take no undefined inputs: a bias-free layer with gradients gets zeros)
    const torch::Tensor y =
        grad ? Dense::apply(x2, w, bias.defined() ? bias : torch::zeros({w.size(0)}, w.options()))
             : denseForward(x2, w, bias);
    return y.view(shape);
}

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
    const bool grad = torch::GradMode::is_enabled() &&
                      (query.requires_grad() || context.requires_grad() ||
                       m_q->weight.requires_grad() || m_out->weight.requires_grad());
    if (!grad && query.scalar_type() == torch::kFloat && query.device().is_cpu() &&
        dh * m_heads == d)
        return dense(m_out,
                     attendInPlace(dense(m_q, query).contiguous(), dense(m_k, context).contiguous(),
                                   dense(m_v, context).contiguous(), m_heads, keyMask));
    torch::Tensor q, k, v;
    if (is_training() && query.is_same(context)) {
        // Self-attention in training: one product with the three weights stacked (fewer, larger
        // matrix products forward and backward; the same values).
        const std::vector<torch::Tensor> qkv =
            dense(query, torch::cat({m_q->weight, m_k->weight, m_v->weight}, 0),
                  torch::cat({m_q->bias, m_k->bias, m_v->bias}, 0))
                .chunk(3, -1);
        q = split(qkv[0], tq);
        k = split(qkv[1], tk);
        v = split(qkv[2], tk);
    } else {
        q = split(dense(m_q, query), tq);
        k = split(dense(m_k, context), tk);
        v = split(dense(m_v, context), tk);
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
    return dense(m_out, attended.transpose(1, 2).reshape({b, tq, d}));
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
        a = nn::dropout(a, m_dropout);
    torch::Tensor y = x + a;
    torch::Tensor f = dense(m_ff2, F::gelu(dense(m_ff1, m_norm2(y))));
    if (drop)
        f = nn::dropout(f, m_dropout);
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
    return y + dense(m_ff2, F::gelu(dense(m_ff1, m_normFf(y))));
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

namespace {

thread_local TrainingStep* t_step = nullptr;

// y = the sum of x over the processes; its gradient is the sum of y's gradients over them (each
// process' loss depends on y, the total loss is their sum).
class AllReduceSum : public torch::autograd::Function<AllReduceSum> {
public:
    static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x,
                                 int64_t reducer) {
        ctx->saved_data["reducer"] = reducer;
        torch::Tensor y = x.detach().clone();
        reinterpret_cast<BatchReducer*>(reducer)->allReduceSum(y);
        return y;
    }
    static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                   torch::autograd::variable_list grads) {
        auto* reducer = reinterpret_cast<BatchReducer*>(ctx->saved_data["reducer"].toInt());
        torch::Tensor g = grads[0].contiguous().clone();
        reducer->allReduceSum(g);
        return {g, torch::Tensor()};
    }
};

}  // namespace

TrainingStepScope::TrainingStepScope(TrainingStep& step) : m_previous(t_step) {
    t_step = &step;
}

TrainingStepScope::~TrainingStepScope() {
    t_step = m_previous;
}

torch::Tensor dropout(const torch::Tensor& x, double p) {
    if (!t_step || p <= 0)
        return torch::dropout(x, p, true);
    const uint64_t callSeed = mixSeed(t_step->dropoutSeed, uint64_t(t_step->dropoutCalls++));
    const int64_t samples = x.size(0), perSample = samples > 0 ? x.numel() / samples : 0;
    torch::Tensor mask = torch::empty({samples, perSample}, torch::kFloat32);
    const float keep = float(1.0 / (1.0 - p));
    float* m = mask.data_ptr<float>();
    for (int64_t b = 0; b < samples; ++b) {
        Rng rng(mixSeed(callSeed, uint64_t(t_step->firstSample + b)));
        for (int64_t i = 0; i < perSample; ++i)
            m[b * perSample + i] = rng.uniform() < p ? 0.0f : keep;
    }
    return x * mask.view(x.sizes()).to(x.dtype());
}

torch::Tensor batchNorm(torch::nn::BatchNorm1d& norm, const torch::Tensor& x) {
    if (!t_step || !t_step->reducer || !norm->is_training() || !norm->options.affine() ||
        !norm->options.track_running_stats())
        return norm(x);
    // Sums in double: the variance comes from E[x^2] - E[x]^2 over the global batch.
    const int64_t channels = x.size(1);
    const std::vector<int64_t> dims =
        x.dim() == 3 ? std::vector<int64_t>{0, 2} : std::vector<int64_t>{0};
    const torch::Tensor xd = x.to(torch::kFloat64);
    const double localCount = double(x.numel() / std::max<int64_t>(channels, 1));
    torch::Tensor stats = torch::cat(
        {xd.sum(dims), (xd * xd).sum(dims), torch::full({1}, localCount, torch::kFloat64)});
    stats = AllReduceSum::apply(stats, reinterpret_cast<int64_t>(t_step->reducer));
    const torch::Tensor count = stats.narrow(0, 2 * channels, 1);
    const torch::Tensor mean = stats.narrow(0, 0, channels) / count;
    const torch::Tensor var = stats.narrow(0, channels, channels) / count - mean * mean;
    const double eps = norm->options.eps();
    std::vector<int64_t> shape(size_t(x.dim()), 1);
    shape[1] = channels;
    const torch::Tensor scale = (torch::rsqrt(var + eps) * norm->weight.to(torch::kFloat64));
    torch::Tensor y =
        (xd - mean.view(shape)) * scale.view(shape) + norm->bias.to(torch::kFloat64).view(shape);
    {
        torch::NoGradGuard noGrad;
        const double n = count.item<double>();
        norm->num_batches_tracked.add_(1);
        // No momentum: a cumulative average, as torch's.
        const double momentum = norm->options.momentum().has_value()
                                    ? *norm->options.momentum()
                                    : 1.0 / double(norm->num_batches_tracked.item<int64_t>());
        norm->running_mean.mul_(1 - momentum).add_(mean.detach().to(torch::kFloat32), momentum);
        norm->running_var.mul_(1 - momentum)
            .add_((var.detach() * (n / std::max(n - 1, 1.0))).to(torch::kFloat32), momentum);
    }
    return y.to(x.dtype());
}

ConvBlockImpl::ConvBlockImpl(int64_t in, int64_t out, int64_t stride, bool replicatePad) {
    auto options = torch::nn::Conv1dOptions(in, out, 5).stride(stride).padding(2);
    if (replicatePad)
        options.padding_mode(torch::kReplicate);
    m_conv = register_module("conv", torch::nn::Conv1d(options));
    m_norm = register_module("norm", torch::nn::BatchNorm1d(out));
}

torch::Tensor ConvBlockImpl::forward(const torch::Tensor& x) {
    return batchNorm(m_norm,
                     F::leaky_relu(m_conv(x), F::LeakyReLUFuncOptions().negative_slope(0.2)));
}

LayerWeights::LayerWeights(TransformerLayerImpl& layer) {
    c10::InferenceMode inference;
    const AttentionImpl& a = *layer.m_attention;
    norm1Weight = layer.m_norm1->weight.detach();
    norm1Bias = layer.m_norm1->bias.detach();
    eps1 = layer.m_norm1->options.eps();
    norm2Weight = layer.m_norm2->weight.detach();
    norm2Bias = layer.m_norm2->bias.detach();
    eps2 = layer.m_norm2->options.eps();
    qkvWeight = torch::cat({a.m_q->weight, a.m_k->weight, a.m_v->weight}, 0).contiguous();
    qkvBias = torch::cat({a.m_q->bias, a.m_k->bias, a.m_v->bias}, 0).contiguous();
    outWeight = a.m_out->weight.detach().contiguous();
    outBias = a.m_out->bias.detach();
    ff1Weight = layer.m_ff1->weight.detach().contiguous();
    ff1Bias = layer.m_ff1->bias.detach();
    ff2Weight = layer.m_ff2->weight.detach().contiguous();
    ff2Bias = layer.m_ff2->bias.detach();
    dim = outWeight.size(0);
    heads = a.m_heads;
    ffn = ff1Weight.size(0);
}

TransformerRunner::TransformerRunner(TransformerImpl& transformer) {
    for (const auto& module : *transformer.m_layers) {
        m_layers.emplace_back(*module->as<TransformerLayerImpl>());
        m_dim = m_layers.back().dim;
        m_heads = m_layers.back().heads;
        m_ffn = std::max(m_ffn, m_layers.back().ffn);
    }
}

torch::Tensor TransformerRunner::forward(const torch::Tensor& x) const {
    c10::InferenceMode inference;
    TORCH_CHECK(x.dim() == 3 && x.size(2) == m_dim && x.scalar_type() == torch::kFloat &&
                    x.device().is_cpu(),
                "TransformerRunner: expected float [B, T, ", m_dim, "] on the CPU, got ",
                x.sizes());
    torch::Tensor out = x.clone(at::MemoryFormat::Contiguous);
    const int64_t batch = x.size(0), t = x.size(1);
    // Groups of sequences whose work buffers stay in cache (each product still runs per
    // sequence, on the weights the group shares).
    constexpr int64_t kGroup = 8;
    float* p = out.data_ptr<float>();
    for (int64_t b = 0; b < batch; b += kGroup)
        run(p + b * t * m_dim, std::min(kGroup, batch - b), t);
    return out;
}

void TransformerRunner::run(float* xp, int64_t count, int64_t t) const {
    const int64_t d = m_dim, h = m_heads, dh = d / h, rows = count * t;
    const float scale = float(1.0 / std::sqrt(double(dh)));
    const auto options = torch::TensorOptions().dtype(torch::kFloat);
    torch::Tensor y = torch::empty({rows, d}, options), qkv = torch::empty({rows, 3 * d}, options);
    torch::Tensor scores = torch::empty({h * t, t}, options), probs = torch::empty_like(scores);
    torch::Tensor attended = torch::empty({rows, d}, options);
    torch::Tensor hidden = torch::empty({rows * m_ffn}, options);
    float *yp = y.data_ptr<float>(), *qp = qkv.data_ptr<float>(), *sp = scores.data_ptr<float>();
    float *pp = probs.data_ptr<float>(), *ap = attended.data_ptr<float>();
    float* hp = hidden.data_ptr<float>();
    // Every operation below runs per sequence, on exactly the shapes a sequence run alone has:
    // the sequences of a group share the weights in cache, never a product or a kernel call.
    auto rowsOf = [&](float* base, int64_t b, int64_t width) {
        return torch::from_blob(base + b * t * width, {t, width}, options);
    };
    for (const Layer& l : m_layers) {
        const int64_t f = l.ffn;
        const float *qkvWeight = l.qkvWeight.data_ptr<float>(),
                    *qkvBias = l.qkvBias.data_ptr<float>();
        for (int64_t b = 0; b < count; ++b) {  // Q, K, V of every row: one product
            const torch::Tensor n =
                at::layer_norm(rowsOf(xp, b, d), {d}, l.norm1Weight, l.norm1Bias, l.eps1);
            float* q = qp + b * t * 3 * d;
            fillRows(q, t, 3 * d, 3 * d, qkvBias);
            sgemm(false, true, t, 3 * d, d, n.data_ptr<float>(), d, qkvWeight, d, 1.0f, q, 3 * d);
        }
        for (int64_t b = 0; b < count; ++b) {
            // Per head: scaled scores, softmax, weighted values, read and written in place.
            const float* q = qp + b * t * 3 * d;
            for (int64_t i = 0; i < h; ++i)
                sgemm(false, true, t, t, dh, q + i * dh, 3 * d, q + d + i * dh, 3 * d, 0.0f,
                      sp + i * t * t, t, scale);
            at::_softmax_out(probs, scores, 1, false);
            for (int64_t i = 0; i < h; ++i)
                sgemm(false, false, t, dh, t, pp + i * t * t, t, q + 2 * d + i * dh, 3 * d, 0.0f,
                      ap + b * t * d + i * dh, d);
        }
        const float* outBias = l.outBias.data_ptr<float>();
        for (int64_t r = 0; r < rows; ++r)  // y = x + attended W_out^T + b_out
            for (int64_t e = 0; e < d; ++e)
                yp[r * d + e] = xp[r * d + e] + outBias[e];
        for (int64_t b = 0; b < count; ++b)
            sgemm(false, true, t, d, d, ap + b * t * d, d, l.outWeight.data_ptr<float>(), d, 1.0f,
                  yp + b * t * d, d);
        for (int64_t b = 0; b < count; ++b) {  // FFN(LN(y)), first layer and GELU
            const torch::Tensor n =
                at::layer_norm(rowsOf(yp, b, d), {d}, l.norm2Weight, l.norm2Bias, l.eps2);
            float* hb = hp + b * t * f;
            fillRows(hb, t, f, f, l.ff1Bias.data_ptr<float>());
            sgemm(false, true, t, f, d, n.data_ptr<float>(), d, l.ff1Weight.data_ptr<float>(), d,
                  1.0f, hb, f);
            torch::Tensor ff = torch::from_blob(hb, {t * f}, options);
            at::gelu_(ff);  // exact (erf), as F::gelu
        }
        const float* ff2Bias = l.ff2Bias.data_ptr<float>();
        for (int64_t r = 0; r < rows; ++r)  // x = y + FFN(LN(y))
            for (int64_t e = 0; e < d; ++e)
                xp[r * d + e] = yp[r * d + e] + ff2Bias[e];
        for (int64_t b = 0; b < count; ++b)
            sgemm(false, true, t, d, f, hp + b * t * f, f, l.ff2Weight.data_ptr<float>(), f, 1.0f,
                  xp + b * t * d, d);
    }
}

int64_t parameterCount(const torch::nn::Module& module) {
    int64_t n = 0;
    for (const auto& p : module.parameters())
        n += p.numel();
    return n;
}

}  // namespace ls::nn
