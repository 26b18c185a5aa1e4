#include "core/eval/baselines.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>

#include "core/base/rng.h"
#include "core/metrics/sequencemetrics.h"
#include "core/model/generator.h"
#include "core/motion/smoothing.h"

namespace ls {

namespace {

constexpr int kEmbedTime = 16;   // audio embedding: time steps after pooling
constexpr int kEmbedBands = 32;  // and mel bands (4 adjacent bins each)

MotionSequence trainListener(const L2LSplit& train, int i) {
    return train.listenerSequence(i);
}

// Nearest training sequence under a feature map; returns its listener.
class NearestNeighbour final : public ListenerMethod {
public:
    NearestNeighbour(std::string label, std::shared_ptr<const L2LSplit> train,
                     Eigen::MatrixXf features,
                     std::function<Eigen::VectorXf(const EvalInput&)> embed)
        : m_label(std::move(label)),
          m_train(std::move(train)),
          m_features(std::move(features)),
          m_embed(std::move(embed)) {}
    std::string name() const override { return m_label; }
    Result<MotionSequence> predict(const EvalInput& input, int) override {
        const Eigen::VectorXf q = m_embed(input);
        Eigen::Index best = 0;
        (m_features.rowwise() - q.transpose()).rowwise().squaredNorm().minCoeff(&best);
        return trainListener(*m_train, int(best)).heldTo(input.speaker->frames());
    }

private:
    std::string m_label;
    std::shared_ptr<const L2LSplit> m_train;
    Eigen::MatrixXf m_features;  // training sequences x feature dims
    std::function<Eigen::VectorXf(const EvalInput&)> m_embed;
};

class RandomSequence final : public ListenerMethod {
public:
    RandomSequence(std::shared_ptr<const L2LSplit> train, uint64_t seed)
        : m_train(std::move(train)), m_seed(seed) {}
    std::string name() const override { return "Random"; }
    bool stochastic() const override { return true; }
    Result<MotionSequence> predict(const EvalInput& input, int sample) override {
        Rng rng(mixSeed(mixSeed(m_seed, uint64_t(input.index)), uint64_t(sample) + 1));
        const int i = int(rng.uniformInt(0, m_train->count - 1));
        return trainListener(*m_train, i).heldTo(input.speaker->frames());
    }

private:
    std::shared_ptr<const L2LSplit> m_train;
    uint64_t m_seed;
};

class MedianFrame final : public ListenerMethod {
public:
    explicit MedianFrame(Eigen::Matrix<float, 1, kMotionDims> median) : m_median(median) {}
    std::string name() const override { return "Median"; }
    Result<MotionSequence> predict(const EvalInput& input, int) override {
        MotionSequence out(input.speaker->frames());
        for (int t = 0; t < out.frames(); ++t)
            out.data().row(t) = m_median;
        return out;
    }

private:
    Eigen::Matrix<float, 1, kMotionDims> m_median;
};

class Mirror final : public ListenerMethod {
public:
    explicit Mirror(int delay) : m_delay(std::max(delay, 0)) {}
    std::string name() const override { return m_delay > 0 ? "Delayed Mirror" : "Mirror"; }
    Result<MotionSequence> predict(const EvalInput& input, int) override {
        const MotionSequence smooth = bilateralSmooth(*input.speaker);
        MotionSequence out(smooth.frames());
        for (int t = 0; t < out.frames(); ++t)
            out.data().row(t) = smooth.data().row(std::max(t - m_delay, 0));
        return out;
    }

private:
    int m_delay;
};

class RandomExpression final : public ListenerMethod {
public:
    RandomExpression(Eigen::VectorXf mean, Eigen::VectorXf std, uint64_t seed)
        : m_mean(std::move(mean)), m_std(std::move(std)), m_seed(seed) {}
    std::string name() const override { return "Random Expression"; }
    bool stochastic() const override { return true; }
    Result<MotionSequence> predict(const EvalInput& input, int sample) override {
        Rng rng(mixSeed(mixSeed(m_seed, uint64_t(input.index)), uint64_t(sample) + 1));
        MotionSequence out(input.speaker->frames());
        for (int t = 0; t < out.frames(); ++t)
            for (int c = 0; c < kMotionDims; ++c)
                out.data()(t, c) = float(m_mean(c) + m_std(c) * rng.normal());
        return out;
    }

private:
    Eigen::VectorXf m_mean, m_std;
    uint64_t m_seed;
};

// Tokens drawn uniformly per window and decoded through the Generator's span decoder: every
// window is restored as a pinned token, so no predictor step runs.
class RandomWalk final : public ListenerMethod {
public:
    RandomWalk(std::shared_ptr<const ModelBundle> model, uint64_t seed)
        : m_model(std::move(model)), m_seed(seed) {}
    std::string name() const override { return "Ours Random Walk"; }
    bool stochastic() const override { return true; }
    Result<MotionSequence> predict(const EvalInput& input, int sample) override {
        const uint64_t seed = mixSeed(mixSeed(m_seed, uint64_t(input.index)), uint64_t(sample) + 1);
        auto g = Generator::create(m_model, *input.mel, input.speaker, seed);
        if (!g.ok())
            return makeError(g.error().code, "Random Walk on test sequence " +
                                                 std::to_string(input.index) + ": " +
                                                 g.error().message);
        Rng rng(seed);
        const int codes = m_model->config().vq.codebookSize;
        for (int k = 0; k < g->windowCount(); ++k) {
            TokenEntry e;
            e.code = int(rng.uniformInt(0, codes - 1));
            e.pinned = true;
            e.seed = g->tokens()[size_t(k)].seed;
            e.origin = TokenOrigin::Manual;
            g->restoreWindow(k, e);
        }
        MotionSequence out = g->motion();
        return out.heldTo(input.speaker->frames());
    }

private:
    std::shared_ptr<const ModelBundle> m_model;
    uint64_t m_seed;
};

Eigen::VectorXf audioEmbedding(const float* mel, int rows) {
    Eigen::VectorXf e = Eigen::VectorXf::Zero(kEmbedTime * kEmbedBands);
    Eigen::VectorXf count = Eigen::VectorXf::Zero(kEmbedTime * kEmbedBands);
    for (int r = 0; r < rows; ++r) {
        const int tb = std::min(kEmbedTime - 1, r * kEmbedTime / std::max(rows, 1));
        for (int b = 0; b < kMelBins; ++b) {
            const int fb = b * kEmbedBands / kMelBins;
            e(tb * kEmbedBands + fb) += mel[size_t(r) * kMelBins + size_t(b)];
            count(tb * kEmbedBands + fb) += 1;
        }
    }
    return e.cwiseQuotient(count.cwiseMax(1.0f));
}

}  // namespace

std::vector<std::string> baselineNames() {
    return {"nn_motion",      "nn_audio",          "random",     "median", "mirror",
            "delayed_mirror", "random_expression", "random_walk"};
}

std::string baselineLabel(const std::string& name) {
    static const std::map<std::string, std::string> labels = {
        {"nn_motion", "NN motion"},
        {"nn_audio", "NN audio"},
        {"random", "Random"},
        {"median", "Median"},
        {"mirror", "Mirror"},
        {"delayed_mirror", "Delayed Mirror"},
        {"random_expression", "Random Expression"},
        {"random_walk", "Ours Random Walk"}};
    const auto it = labels.find(name);
    return it == labels.end() ? name : it->second;
}

Result<std::unique_ptr<ListenerMethod>> makeBaseline(const std::string& name,
                                                     const BaselineContext& context) {
    const auto& names = baselineNames();
    if (std::find(names.begin(), names.end(), name) == names.end())
        return makeError(
            ErrorCode::InvalidArgument, "unknown baseline '" + name + "' (known: " + [&] {
                std::string s;
                for (const auto& n : names)
                    s += (s.empty() ? "" : ", ") + n;
                return s;
            }() + ")");
    std::unique_ptr<ListenerMethod> method;
    if (name == "mirror")
        method = std::make_unique<Mirror>(0);
    else if (name == "delayed_mirror")
        method = std::make_unique<Mirror>(context.delayFrames);
    if (method)
        return method;
    if (!context.train || context.train->count == 0)
        return makeError(ErrorCode::Value, "baseline " + name + ": the training split is empty");
    const L2LSplit& train = *context.train;
    const int n = train.count, frames = train.frames;
    const size_t frameValues = size_t(frames) * kMotionDims;
    if (name == "nn_motion") {
        // Per-column training speaker std, so that every column counts alike.
        const NormStats stats = NormStats::compute(train.speaker, kMotionDims);
        Eigen::MatrixXf features(n, frameValues);
        for (int i = 0; i < n; ++i)
            for (size_t v = 0; v < frameValues; ++v) {
                const int c = int(v % kMotionDims);
                features(i, Eigen::Index(v)) =
                    (train.speaker[size_t(i) * frameValues + v] - stats.mean(c)) / stats.std(c);
            }
        auto embed = [stats, frames](const EvalInput& in) {
            Eigen::VectorXf q = Eigen::VectorXf::Zero(Eigen::Index(frames) * kMotionDims);
            for (int t = 0; t < frames; ++t)
                for (int c = 0; c < kMotionDims; ++c) {
                    const int src = std::min(t, in.speaker->frames() - 1);
                    q(t * kMotionDims + c) =
                        (in.speaker->data()(src, c) - stats.mean(c)) / stats.std(c);
                }
            return q;
        };
        return std::unique_ptr<ListenerMethod>(std::make_unique<NearestNeighbour>(
            "NN motion", context.train, std::move(features), embed));
    }
    if (name == "nn_audio") {
        if (train.audio.empty())
            return makeError(ErrorCode::NotFound,
                             "baseline nn_audio: the training split was read without audio");
        const int rows = frames * kAudioPerMotionFrame;
        Eigen::MatrixXf features(n, kEmbedTime * kEmbedBands);
        for (int i = 0; i < n; ++i)
            features.row(i) =
                audioEmbedding(train.audio.data() + size_t(i) * size_t(rows) * kMelBins, rows)
                    .transpose();
        const Eigen::VectorXf mean = features.colwise().mean().transpose();
        const Eigen::VectorXf std =
            ((features.rowwise() - mean.transpose()).colwise().squaredNorm() / float(n))
                .cwiseSqrt()
                .cwiseMax(1e-6f)
                .transpose();
        for (int i = 0; i < n; ++i)
            features.row(i) = (features.row(i) - mean.transpose()).cwiseQuotient(std.transpose());
        auto embed = [mean, std](const EvalInput& in) {
            const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m = *in.mel;
            return Eigen::VectorXf(
                (audioEmbedding(m.data(), int(m.rows())) - mean).cwiseQuotient(std));
        };
        return std::unique_ptr<ListenerMethod>(std::make_unique<NearestNeighbour>(
            "NN audio", context.train, std::move(features), embed));
    }
    if (name == "random")
        return std::unique_ptr<ListenerMethod>(
            std::make_unique<RandomSequence>(context.train, context.seed));
    if (name == "median") {
        Eigen::Matrix<float, 1, kMotionDims> median;
        std::vector<float> column(size_t(n) * size_t(frames));
        for (int c = 0; c < kMotionDims; ++c) {
            for (size_t r = 0; r < column.size(); ++r)
                column[r] = train.listener[r * kMotionDims + size_t(c)];
            auto mid = column.begin() + long(column.size() / 2);
            std::nth_element(column.begin(), mid, column.end());
            median(c) = *mid;
        }
        return std::unique_ptr<ListenerMethod>(std::make_unique<MedianFrame>(median));
    }
    if (name == "random_expression") {
        const NormStats stats = NormStats::compute(train.listener, kMotionDims, 0.0f);
        return std::unique_ptr<ListenerMethod>(
            std::make_unique<RandomExpression>(stats.mean, stats.std, context.seed));
    }
    // random_walk
    if (!context.model)
        return makeError(ErrorCode::NotFound, "baseline random_walk needs a model bundle");
    if (context.model->config().predictor.noVq)
        return makeError(ErrorCode::NotFound, "baseline random_walk needs a VQ model; " +
                                                  context.model->id() + " is a NoVQ ablation");
    return std::unique_ptr<ListenerMethod>(
        std::make_unique<RandomWalk>(context.model, context.seed));
}

Result<std::vector<double>> trainingSynchronyTlcc(
    const L2LSplit& train,
    const std::function<Result<std::vector<double>>(const MotionSequence&)>& signal, int maxLag,
    Progress& progress) {
    std::vector<std::vector<double>> lead, follow;
    for (int i = 0; i < train.count; ++i) {
        if (i % 32 == 0 && progress.isCancelled())
            return makeError(ErrorCode::Cancelled, "evaluation cancelled");
        auto spk = signal(train.speakerSequence(i));
        auto lis = signal(train.listenerSequence(i));
        if (!spk.ok() || !lis.ok())
            return makeError((!spk.ok() ? spk : lis).error().code,
                             "synchrony signal of training sequence " + std::to_string(i) + ": " +
                                 (!spk.ok() ? spk : lis).error().message);
        lead.push_back(std::move(*spk));
        follow.push_back(std::move(*lis));
    }
    return pooledTlcc(lead, follow, maxLag);
}

}  // namespace ls
