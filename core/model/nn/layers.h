#pragma once

// Transformer building blocks. Batch-first everywhere: sequences are [B, T, D] (libtorch 1.13's
// own TransformerEncoder is [T, B, D] only and post-LayerNorm; the reference is pre-LayerNorm).
#include <torch/torch.h>

namespace ls::nn {

class PredictorStepper;
class TransformerRunner;
struct LayerWeights;

// Batched matrix product for float32 CPU tensors, with its gradient: a [N, M, K] times b
// [N, K, P] (or, with transposeB, b [N, P, K], multiplied as its transpose), giving [N, M, P].
// The same values as torch::matmul, computed as one sgemm per matrix straight from the tensors'
// memory, in parallel over N (why: docs/model.md, "Benchmark"). Other dtypes and devices fall
// back to torch::matmul.
torch::Tensor batchedMatmul(const torch::Tensor& a, const torch::Tensor& b, bool transposeB);

// A linear layer: y = x W^T + b over x's last dimension, with its gradient: x [..., in], weight
// [out, in], bias [out] (or undefined). The same values as torch::nn::functional::linear (up to
// float rounding), with the products done by oneDNN's sgemm (see sgemm below). Other dtypes and
// devices fall back to libtorch's linear.
torch::Tensor dense(const torch::Tensor& x, const torch::Tensor& weight,
                    const torch::Tensor& bias = {});
inline torch::Tensor dense(const torch::nn::Linear& layer, const torch::Tensor& x) {
    return dense(x, layer->weight, layer->bias);
}

// Row-major single-precision C = op(A) op(B) + beta C, op(A) m x k, op(B) k x n, through
// oneDNN (the library libtorch's convolutions use), which picks its kernels for the processor at
// run time, instead of the BLAS libtorch 1.13 sends its own products to (docs/model.md,
// "Benchmark", has why and the figures). Threads: OpenMP's, as libtorch's (single-threaded
// inside a parallel region).
void sgemm(bool transA, bool transB, int64_t m, int64_t n, int64_t k, const float* a, int64_t lda,
           const float* b, int64_t ldb, float beta, float* c, int64_t ldc, float alpha = 1.0f);

// `rows` copies of bias[0, n) into y (row stride ld): the starting value of a product
// accumulated with beta = 1.
void fillRows(float* y, int64_t rows, int64_t n, int64_t ld, const float* bias);

// For its scope, oneDNN's products and libtorch's operations on the calling thread run on that
// thread alone (its OpenMP thread count set to 1, restored on exit): for a chain of tiny
// products, where waking a second thread for each costs more than it saves.
class SingleThreaded {
public:
    SingleThreaded();
    ~SingleThreaded();
    SingleThreaded(const SingleThreaded&) = delete;
    SingleThreaded& operator=(const SingleThreaded&) = delete;

private:
    int m_threads;
};

// Multi-head attention with separate query / key / value projections.
class AttentionImpl : public torch::nn::Module {
public:
    AttentionImpl(int64_t dim, int64_t heads);
    // query [B, Tq, D], keys/values from `context` [B, Tk, D]; `keyMask` [B, Tk] bool, true =
    // ignore that key (optional). Returns [B, Tq, D].
    torch::Tensor forward(const torch::Tensor& query, const torch::Tensor& context,
                          const torch::Tensor& keyMask = {});

private:
    friend struct LayerWeights;
    int64_t m_heads;
    torch::nn::Linear m_q{nullptr}, m_k{nullptr}, m_v{nullptr}, m_out{nullptr};
};
TORCH_MODULE(Attention);

// Pre-LayerNorm encoder layer: x += attn(LN(x)); x += FFN(LN(x)), GELU, no dropout.
class TransformerLayerImpl : public torch::nn::Module {
public:
    // `dropout` applies to the attention and FFN outputs in training mode (0: none, as the
    // reference).
    TransformerLayerImpl(int64_t dim, int64_t heads, int64_t ffn, double dropout = 0.0);
    torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& keyMask = {});  // [B,T,D]

private:
    friend struct LayerWeights;
    double m_dropout;
    torch::nn::LayerNorm m_norm1{nullptr}, m_norm2{nullptr};
    Attention m_attention{nullptr};
    torch::nn::Linear m_ff1{nullptr}, m_ff2{nullptr};
};
TORCH_MODULE(TransformerLayer);

// Cross-modal layer: the stream x is updated by attending from `query` (fixed, e.g. the raw
// audio embedding) over x: x = attn(LN_q(query), LN_x(x)) + x; x += FFN(LN(x)).
// query and x must have the same length.
class CrossModalLayerImpl : public torch::nn::Module {
public:
    CrossModalLayerImpl(int64_t dim, int64_t heads, int64_t ffn);
    torch::Tensor forward(const torch::Tensor& query, const torch::Tensor& x);  // [B,T,D] each

private:
    torch::nn::LayerNorm m_normQuery{nullptr}, m_normContext{nullptr}, m_normFf{nullptr};
    Attention m_attention{nullptr};
    torch::nn::Linear m_ff1{nullptr}, m_ff2{nullptr};
};
TORCH_MODULE(CrossModalLayer);

// A stack of TransformerLayers.
class TransformerImpl : public torch::nn::Module {
public:
    TransformerImpl(int64_t layers, int64_t dim, int64_t heads, int64_t ffn, double dropout = 0.0);
    torch::Tensor forward(torch::Tensor x, const torch::Tensor& keyMask = {});

private:
    friend class PredictorStepper;
    friend class TransformerRunner;
    torch::nn::ModuleList m_layers;
};
TORCH_MODULE(Transformer);

// One TransformerLayer's weights for the inference paths (TransformerRunner, PredictorStepper):
// the module's parameters, detached (shared, not copied), with Q, K and V stacked (a copy).
struct LayerWeights {
    explicit LayerWeights(TransformerLayerImpl& layer);
    torch::Tensor norm1Weight, norm1Bias, norm2Weight, norm2Bias;
    torch::Tensor qkvWeight, qkvBias;  // [3D, D], [3D]: q, k and v stacked
    torch::Tensor outWeight, outBias, ff1Weight, ff1Bias, ff2Weight, ff2Bias;
    double eps1 = 1e-5, eps2 = 1e-5;
    int64_t dim = 0, heads = 1, ffn = 0;
};

// Inference of a Transformer stack (no gradients, no key mask, float32 on the CPU) with few
// operations: per layer and sequence, four oneDNN products on the module's weights (Q, K and V
// stacked once, at construction; output; the two FFN layers) plus two per head, the residuals as
// plain loops, and LayerNorm, softmax and GELU as libtorch's vectorised kernels on the work
// buffers (why: docs/model.md, "Generation"). The same mathematics as the module (equal up to
// float rounding). Each sequence of a batch runs by itself, on the shapes it has alone, so its
// result never depends on the others (batched products round differently by batch size; this also
// assumes the kernels' results do not depend on where in memory a sequence sits, which the tests
// check, with sequences at unaligned offsets too). It keeps the module's weights (the stacked
// ones copied): rebuild it if they change. forward may run on several threads at once (its
// buffers are per call).
class TransformerRunner {
public:
    explicit TransformerRunner(TransformerImpl& transformer);
    torch::Tensor forward(const torch::Tensor& x) const;  // [B, T, D] -> [B, T, D]

private:
    using Layer = LayerWeights;
    // `count` sequences x [count, T, D], in place.
    void run(float* x, int64_t count, int64_t t) const;

    std::vector<Layer> m_layers;
    int64_t m_dim = 0, m_heads = 1, m_ffn = 0;
};

// Sums a tensor across the processes of a data-parallel training run, in place, with the same
// bits on every process (nn::Collective). Throws when a process is lost.
class BatchReducer {
public:
    virtual ~BatchReducer() = default;
    virtual void allReduceSum(torch::Tensor& t) = 0;
};

// What a training step tells the layers for its scope (the trainer sets it; thread-local), so
// that one batch split across processes trains as the whole batch in one process would
// (docs/model.md, "Distributed training"):
// - dropout masks are drawn per sample from (dropoutSeed, call, global sample index), not from
//   libtorch's generator, so a sample gets the same mask whichever process holds it;
// - with a reducer, batch norms in training mode normalise with the statistics of the global
//   batch (summed across processes, with the gradient through them), and update their running
//   statistics from it.
struct TrainingStep {
    uint64_t dropoutSeed = 0;
    int64_t firstSample = 0;  // this process' first sample in the global batch
    BatchReducer* reducer = nullptr;
    int64_t dropoutCalls = 0;  // advanced by each dropout
};

class TrainingStepScope {
public:
    explicit TrainingStepScope(TrainingStep& step);
    ~TrainingStepScope();
    TrainingStepScope(const TrainingStepScope&) = delete;
    TrainingStepScope& operator=(const TrainingStepScope&) = delete;

private:
    TrainingStep* m_previous;
};

// Inverted dropout with probability p (training only; callers check): keyed masks inside a
// TrainingStepScope, torch::dropout outside one.
torch::Tensor dropout(const torch::Tensor& x, double p);

// norm(x) for [B, C] or [B, C, T], with global-batch statistics inside a TrainingStepScope
// that has a reducer (training mode only).
torch::Tensor batchNorm(torch::nn::BatchNorm1d& norm, const torch::Tensor& x);

// Conv1d -> LeakyReLU(0.2) -> BatchNorm over [B, C, T].
class ConvBlockImpl : public torch::nn::Module {
public:
    ConvBlockImpl(int64_t in, int64_t out, int64_t stride, bool replicatePad);
    torch::Tensor forward(const torch::Tensor& x);

private:
    torch::nn::Conv1d m_conv{nullptr};
    torch::nn::BatchNorm1d m_norm{nullptr};
};
TORCH_MODULE(ConvBlock);

// Total number of parameter elements (trainable and not).
int64_t parameterCount(const torch::nn::Module& module);

}  // namespace ls::nn
