#include "core/model/codebook.h"

#include <algorithm>
#include <string>

#include "core/model/generator.h"
#include "core/model/nn/modelstate.h"
#include "core/model/tokenpick.h"

namespace ls {

namespace {

constexpr int64_t kBatch = 64;  // sequences or windows per batched forward call

Status checkTokenModel(const ModelBundle& bundle) {
    if (bundle.config().predictor.noVq)
        return makeError(ErrorCode::Unsupported,
                         "model " + bundle.id() + " is a NoVQ model: it has no codebook");
    return {};
}

// Row-major float copy of a [rows, 56] tensor into a MotionSequence.
MotionSequence toMotion(const torch::Tensor& t, const NormStats* denormalise) {
    const torch::Tensor c = t.contiguous().to(torch::kFloat32);
    MotionMatrix m(c.size(0), kMotionDims);
    std::copy_n(c.data_ptr<float>(), c.numel(), m.data());
    if (denormalise)
        denormalise->denormalize(m);
    return MotionSequence(std::move(m), kDefaultFps);
}

// A [N, frames, dims] tensor of a flat split array, normalised with `stats`.
torch::Tensor splitTensor(const std::vector<float>& values, int count, int frames, int dims,
                          const NormStats& stats) {
    std::vector<float> copy = values;
    stats.normalize(copy);
    return torch::from_blob(copy.data(), {count, frames, dims}, torch::kFloat32).clone();
}

}  // namespace

Eigen::MatrixXf codebookVectors(const ModelBundle& bundle) {
    if (bundle.config().predictor.noVq)
        return {};
    c10::InferenceMode inference;
    const torch::Tensor book = bundle.state().vq->codeVectors().to(torch::kFloat32).contiguous();
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(book.size(0),
                                                                            book.size(1));
    std::copy_n(book.data_ptr<float>(), book.numel(), m.data());
    return m;
}

Result<std::vector<MotionSequence>> decodeTokenBatch(const ModelBundle& bundle,
                                                     const std::vector<std::vector<int>>& codes,
                                                     bool denormalise) {
    LS_TRY(checkTokenModel(bundle));
    const int k = bundle.config().vq.codebookSize;
    if (codes.empty() || codes.front().empty())
        return makeError(ErrorCode::InvalidArgument, "decode: no tokens given");
    const size_t length = codes.front().size();
    for (const auto& row : codes) {
        if (row.size() != length)
            return makeError(ErrorCode::InvalidArgument,
                             "decode: token sequences of different lengths in one batch");
        for (int c : row)
            if (c < 0 || c >= k)
                return makeError(ErrorCode::InvalidArgument,
                                 "decode: code " + std::to_string(c) + " outside [0, " +
                                     std::to_string(k) + ") of model " + bundle.id());
    }
    c10::InferenceMode inference;
    nn::VqVae vq = bundle.state().vq;
    std::vector<MotionSequence> out;
    out.reserve(codes.size());
    for (size_t start = 0; start < codes.size(); start += kBatch) {
        const size_t n = std::min<size_t>(kBatch, codes.size() - start);
        torch::Tensor idx = torch::zeros({int64_t(n), int64_t(length)}, torch::kLong);
        auto a = idx.accessor<int64_t, 2>();
        for (size_t i = 0; i < n; ++i)
            for (size_t j = 0; j < length; ++j)
                a[int64_t(i)][int64_t(j)] = codes[start + i][j];
        const torch::Tensor motion = vq->decodeIndices(idx);  // [n, 8 * length, 56]
        for (size_t i = 0; i < n; ++i)
            out.push_back(
                toMotion(motion[int64_t(i)], denormalise ? &bundle.listenerStats() : nullptr));
    }
    return out;
}

Result<MotionSequence> decodeTokens(const ModelBundle& bundle, const std::vector<int>& codes,
                                    bool denormalise) {
    LS_ASSIGN_OR_RETURN(std::vector<MotionSequence> batch,
                        decodeTokenBatch(bundle, {codes}, denormalise));
    return std::move(batch.front());
}

Result<std::vector<int>> encodeMotion(const ModelBundle& bundle, const MotionSequence& motion,
                                      bool normalised) {
    LS_TRY(checkTokenModel(bundle));
    const int span = bundle.config().vq.spanFrames;
    const int spans = motion.frames() / span;
    if (spans == 0)
        return makeError(ErrorCode::Shape, "encode: motion of " + std::to_string(motion.frames()) +
                                               " frames is shorter than one " +
                                               std::to_string(span) + "-frame span");
    LS_TRY(motion.checkFinite("encode: motion"));
    MotionMatrix m = motion.data().topRows(spans * span);
    if (!normalised)
        bundle.listenerStats().normalize(m);
    c10::InferenceMode inference;
    const torch::Tensor x =
        torch::from_blob(m.data(), {spans, span, kMotionDims}, torch::kFloat32).clone();
    nn::VqVae vq = bundle.state().vq;
    const torch::Tensor idx = vq->encodeIndices(x).reshape({-1}).contiguous();
    const int64_t* p = idx.data_ptr<int64_t>();
    return std::vector<int>(p, p + idx.numel());
}

Result<MotionSequence> roundTripPerformance(std::shared_ptr<const ModelBundle> bundle,
                                            const MotionSequence& motion) {
    LS_ASSIGN_OR_RETURN(std::vector<int> codes, encodeMotion(*bundle, motion));
    // With every window pinned the speaker side does not matter: silence and a still speaker.
    const int frames = int(codes.size()) * kWindowFrames;
    const Eigen::MatrixXf mel = Eigen::MatrixXf::Zero(4 * frames, 128);
    const MotionSequence still(frames);
    LS_ASSIGN_OR_RETURN(Generator generator, Generator::create(bundle, mel, &still, 1));
    for (size_t k = 0; k < codes.size(); ++k) {
        TokenEntry entry = generator.tokens()[k];
        entry.code = codes[k];
        entry.pinned = true;
        entry.origin = TokenOrigin::Manual;
        generator.restoreWindow(int(k), entry);
    }
    return generator.motion().heldTo(motion.frames());
}

Result<std::vector<std::vector<int>>> encodeListenerSplit(const ModelBundle& bundle,
                                                          const L2LSplit& split,
                                                          Progress& progress) {
    LS_TRY(checkTokenModel(bundle));
    LS_TRY(split.validate("encode"));
    const int span = bundle.config().vq.spanFrames;
    const int spans = split.frames / span;
    if (spans == 0)
        return makeError(ErrorCode::InvalidArgument, "encode: sequences of " +
                                                         std::to_string(split.frames) +
                                                         " frames are shorter than one span");
    c10::InferenceMode inference;
    const torch::Tensor listener =
        splitTensor(split.listener, split.count, split.frames, kMotionDims, bundle.listenerStats());
    std::vector<std::vector<int>> tokens(size_t(split.count));
    nn::VqVae vq = bundle.state().vq;
    for (int64_t start = 0; start < split.count; start += kBatch) {
        const int64_t n = std::min<int64_t>(kBatch, split.count - start);
        std::vector<torch::Tensor> parts;
        for (int s = 0; s < spans; ++s)
            parts.push_back(
                vq->encodeIndices(listener.narrow(0, start, n).narrow(1, s * span, span)));
        const torch::Tensor idx = torch::cat(parts, 1).contiguous();  // [n, windows]
        auto a = idx.accessor<int64_t, 2>();
        for (int64_t i = 0; i < n; ++i)
            for (int64_t j = 0; j < idx.size(1); ++j)
                tokens[size_t(start + i)].push_back(int(a[i][j]));
        progress.update(start + n, split.count, "encoding listener motion");
        if (progress.isCancelled())
            return makeError(ErrorCode::Cancelled, "encoding cancelled");
    }
    return tokens;
}

Result<SplitDistributions> predictSplit(const ModelBundle& bundle, const L2LSplit& split,
                                        const std::vector<std::vector<int>>& tokens,
                                        double temperature, Progress& progress) {
    LS_TRY(checkTokenModel(bundle));
    LS_TRY(split.validate("predict"));
    const ModelConfig& config = bundle.config();
    const int p = config.predictor.pastTokens, w = kWindowFrames,
              f = config.predictor.speakerFrames(), k = config.vq.codebookSize;
    if (split.audio.empty())
        return makeError(ErrorCode::InvalidArgument, "predict: the split has no audio features");
    if (int(tokens.size()) != split.count)
        return makeError(ErrorCode::InvalidArgument,
                         "predict: " + std::to_string(tokens.size()) + " token rows for " +
                             std::to_string(split.count) + " sequences");
    const int windows = tokens.empty() ? 0 : int(tokens.front().size());
    if (windows <= p || windows * w > split.frames)
        return makeError(ErrorCode::InvalidArgument, "predict: " + std::to_string(windows) +
                                                         " windows per sequence leave none after " +
                                                         std::to_string(p) + " past windows");
    SplitDistributions out;
    for (int i = 0; i < split.count; ++i) {
        if (int(tokens[size_t(i)].size()) != windows)
            return makeError(ErrorCode::InvalidArgument, "predict: token rows of unequal length");
        for (int j = p; j < windows; ++j) {
            out.sequence.push_back(i);
            out.window.push_back(j);
        }
    }
    const int64_t rows = int64_t(out.sequence.size());
    out.probability.resize(rows, k);
    c10::InferenceMode inference;
    const torch::Tensor speaker =
        splitTensor(split.speaker, split.count, split.frames, kMotionDims, bundle.speakerStats());
    const torch::Tensor audio =
        splitTensor(split.audio, split.count, 4 * split.frames, kMelBins, bundle.audioStats());
    nn::Predictor predictor = bundle.state().predictor;
    const double guidance = config.predictor.hasNullSpeaker() ? config.sampling.guidance : 1.0;
    for (int64_t start = 0; start < rows; start += kBatch) {
        const int64_t n = std::min<int64_t>(kBatch, rows - start);
        std::vector<torch::Tensor> a, m;
        torch::Tensor past = torch::zeros({n, p}, torch::kLong);
        for (int64_t r = 0; r < n; ++r) {
            const int seq = out.sequence[size_t(start + r)], win = out.window[size_t(start + r)];
            const int64_t first = int64_t(win - p) * w;
            m.push_back(speaker[seq].narrow(0, first, f));
            a.push_back(audio[seq].narrow(0, 4 * first, 4 * f));
            for (int j = 0; j < p; ++j)
                past[r][j] = tokens[size_t(seq)][size_t(win - p + j)];
        }
        const torch::Tensor visible = torch::ones({n, p}, torch::kBool);
        const torch::Tensor speakerTokens =
            predictor->speakerEncoder()(torch::stack(a), torch::stack(m));
        torch::Tensor logits = predictor(speakerTokens, past, visible);  // [n, K]
        torch::Tensor faceLogits;  // factored codes with a face guidance of their own
        if (guidance != 1.0) {     // as the Generator samples: null + g (speaker - null)
            const torch::Tensor null = predictor(torch::zeros_like(speakerTokens), past, visible);
            if (const double fg = config.faceGuidance(guidance);
                config.vq.faceCodes > 0 && fg != guidance)
                faceLogits = (null + fg * (logits - null)).to(torch::kFloat64).contiguous();
            logits = null + guidance * (logits - null);
        }
        const double t = std::max(temperature, 1e-4);
        torch::Tensor z = logits.to(torch::kFloat64);
        if (config.vq.faceCodes > 0 &&
            (config.faceTemperatureScale != 1.0 || faceLogits.defined())) {
            z = z.contiguous();  // as the Generator
            for (int64_t r = 0; r < n; ++r)
                temperFactored(
                    z.data_ptr<double>() + r * k,
                    faceLogits.defined() ? faceLogits.data_ptr<double>() + r * k : nullptr, k,
                    config.vq.faceCodes, t, t * config.faceTemperatureScale);
        } else {
            z = z / t;
        }
        const torch::Tensor prob = torch::softmax(z, 1).to(torch::kFloat32).contiguous();
        auto pa = prob.accessor<float, 2>();
        for (int64_t r = 0; r < n; ++r)
            for (int c = 0; c < k; ++c)
                out.probability(start + r, c) = pa[r][c];
        progress.update(start + n, rows, "predicting windows");
        if (progress.isCancelled())
            return makeError(ErrorCode::Cancelled, "prediction cancelled");
    }
    return out;
}

}  // namespace ls
