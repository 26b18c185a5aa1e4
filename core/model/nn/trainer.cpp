#include "core/model/trainer.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

#include "core/base/fileio.h"
#include "core/base/log.h"
#include "core/base/rng.h"
#include "core/model/modelbundle.h"
#include "core/model/nn/adamw.h"
#include "core/model/nn/modelstate.h"
#include "core/motion/l2ldataset.h"

#include "lsgitcommit.h"  // generated: LS_GIT_COMMIT

namespace ls {

namespace {

using Clock = std::chrono::steady_clock;

double noamRate(double peak, int warmup, int step) {
    const double s = std::max(step, 1), w = std::max(warmup, 1);
    return peak * std::min(s / w, std::sqrt(w / s));
}

template <typename Options>
void setRate(torch::optim::Optimizer& optimizer, double lr) {
    for (auto& group : optimizer.param_groups())
        static_cast<Options&>(group.options()).lr(lr);
}

std::string saveOptimizer(torch::optim::Optimizer& optimizer) {
    torch::serialize::OutputArchive archive;
    optimizer.save(archive);
    std::ostringstream out;
    archive.save_to(out);
    return out.str();
}

void loadOptimizer(torch::optim::Optimizer& optimizer, const std::string& bytes) {
    std::istringstream in(bytes);
    torch::serialize::InputArchive archive;
    archive.load_from(in);
    optimizer.load(archive);
}

// Training data as normalised tensors.
struct Data {
    torch::Tensor listener, speaker, audio;  // [N, 64, 56], [N, 64, 56], [N, 256, 128]
    std::vector<int64_t> train, validation;
};

torch::Tensor toTensor(std::vector<float>& values, std::vector<int64_t> shape) {
    return torch::from_blob(values.data(), shape, torch::kFloat32).clone();
}

Result<Data> loadData(const std::string& dir, nn::ModelState& state, const TrainConfig& train,
                      bool computeStats, bool keepListenerStats) {
    LS_ASSIGN_OR_RETURN(L2LSplit split, readL2LSplit(dir, "train"));
    if (split.count < 2)
        return makeError(
            ErrorCode::Value,
            dir + "/train: needs at least 2 sequences to split train/validation, found " +
                std::to_string(split.count));
    for (const std::vector<float>* v : {&split.listener, &split.speaker, &split.audio})
        for (float x : *v)
            if (!std::isfinite(x))
                return makeError(ErrorCode::Value,
                                 dir + "/train: the arrays hold NaN or Inf values");
    const SplitIndices indices = seededSplit(split.count, train.validationFraction, train.seed);
    Data data;
    data.train.assign(indices.train.begin(), indices.train.end());
    data.validation.assign(indices.validation.begin(), indices.validation.end());
    if (data.validation.empty())
        data.validation.push_back(data.train.back());
    const int64_t n = split.count, t = split.frames;
    if (computeStats) {
        // Stats from the training part only, so validation stays unseen.
        auto rowsOf = [&](const std::vector<float>& all, int64_t perSeq, int dims) {
            std::vector<float> rows;
            rows.reserve(data.train.size() * size_t(perSeq * dims));
            for (int64_t i : data.train)
                rows.insert(rows.end(), all.begin() + i * perSeq * dims,
                            all.begin() + (i + 1) * perSeq * dims);
            return rows;
        };
        if (!keepListenerStats)
            state.listenerStats = NormStats::compute(rowsOf(split.listener, t, 56), 56, 1e-3f);
        state.speakerStats = NormStats::compute(rowsOf(split.speaker, t, 56), 56, 1e-3f);
        state.audioStats = NormStats::compute(rowsOf(split.audio, 4 * t, 128), 128, 1e-3f);
    }
    state.listenerStats.normalize(split.listener);
    state.speakerStats.normalize(split.speaker);
    state.audioStats.normalize(split.audio);
    data.listener = toTensor(split.listener, {n, t, 56});
    data.speaker = toTensor(split.speaker, {n, t, 56});
    data.audio = toTensor(split.audio, {n, 4 * t, 128});
    return data;
}

class Reporter {
public:
    Reporter(std::string stage, int total, int batch,
             const std::function<void(const TrainReport&)>& sink)
        : m_stage(std::move(stage)),
          m_total(total),
          m_batch(batch),
          m_sink(sink),
          m_start(Clock::now()) {}
    void add(double loss) {
        m_sum += loss;
        ++m_count;
        ++m_steps;
    }
    void emit(int step, double validation, bool checkpoint) {
        TrainReport r;
        r.stage = m_stage;
        r.step = step;
        r.totalSteps = m_total;
        r.loss = m_count ? m_sum / m_count : 0.0;
        r.validationLoss = validation;
        const double elapsed = std::chrono::duration<double>(Clock::now() - m_start).count();
        r.stepsPerSecond = elapsed > 0 ? m_steps / elapsed : 0.0;
        r.sequencesPerSecond = r.stepsPerSecond * m_batch;
        r.etaSeconds = r.stepsPerSecond > 0 ? (m_total - step) / r.stepsPerSecond : 0.0;
        r.checkpointSaved = checkpoint;
        if (m_sink)
            m_sink(r);
        m_sum = 0;
        m_count = 0;
    }
    double elapsed() const { return std::chrono::duration<double>(Clock::now() - m_start).count(); }

private:
    std::string m_stage;
    int m_total, m_batch;
    const std::function<void(const TrainReport&)>& m_sink;
    Clock::time_point m_start;
    double m_sum = 0;
    int m_count = 0, m_steps = 0;
};

torch::Tensor gatherCrops(const torch::Tensor& source, const std::vector<int64_t>& seq,
                          const std::vector<int64_t>& start, int64_t length) {
    std::vector<torch::Tensor> crops;
    crops.reserve(seq.size());
    for (size_t i = 0; i < seq.size(); ++i)
        crops.push_back(source[seq[i]].narrow(0, start[i], length));
    return torch::stack(crops);
}

double validateVq(nn::VqVae& vq, const Data& data, int span, std::set<int64_t>* codes) {
    torch::NoGradGuard noGrad;
    vq->eval();
    double sum = 0;
    int batches = 0;
    const int64_t frames = data.listener.size(1);
    for (size_t b = 0; b < data.validation.size(); b += 64) {
        std::vector<int64_t> seq, start;
        for (size_t i = b; i < std::min(data.validation.size(), b + 64); ++i)
            for (int64_t s = 0; s + span <= frames; s += span) {
                seq.push_back(data.validation[i]);
                start.push_back(s);
            }
        const torch::Tensor x = gatherCrops(data.listener, seq, start, span);
        const nn::VqOutput out = vq(x);
        sum += nn::motionL1Loss(out.reconstruction, x).item<double>();
        ++batches;
        if (codes) {
            const torch::Tensor idx = out.indices.flatten().contiguous();
            for (int64_t i = 0; i < idx.numel(); ++i)
                codes->insert(idx[i].item<int64_t>());
        }
    }
    vq->train();
    return batches ? sum / batches : 0.0;
}

// The predictor's examples: target window k of sequence i, with k in [P, windows).
struct Batch {
    torch::Tensor audio, motion, past, visible, target;
    torch::Tensor speakerKeep;  // [B, 1, 1] 1 = the speaker, 0 = the null speaker; or undefined
};

Batch makeBatch(const Data& data, const torch::Tensor& tokens, const PredictorConfig& pc,
                const std::vector<int64_t>& seq, const std::vector<int64_t>& k, int maskIndex) {
    const int64_t p = pc.pastTokens, w = kWindowFrames, f = pc.speakerFrames();
    std::vector<torch::Tensor> audio, motion, past, target;
    for (size_t i = 0; i < seq.size(); ++i) {
        const int64_t first = (k[i] - p) * w;
        motion.push_back(data.speaker[seq[i]].narrow(0, first, f));
        audio.push_back(data.audio[seq[i]].narrow(0, 4 * first, 4 * f));
        if (pc.noVq) {
            past.push_back(data.listener[seq[i]].narrow(0, first, p * w).reshape({p, w * 56}));
            target.push_back(data.listener[seq[i]].narrow(0, k[i] * w, w).reshape({w * 56}));
        } else {
            past.push_back(tokens[seq[i]].narrow(0, k[i] - p, p));
            target.push_back(tokens[seq[i]][k[i]]);
        }
    }
    Batch b{torch::stack(audio),  torch::stack(motion),
            torch::stack(past),   {},
            torch::stack(target), {}};
    // The reference's masking: 0 = no past, 1..P-1 = only the last m windows, >= P = all.
    torch::Tensor visible = torch::zeros({int64_t(seq.size()), p}, torch::kBool);
    for (int64_t j = 0; j < p; ++j)
        if (maskIndex >= p || (maskIndex > 0 && j >= p - maskIndex))
            visible.select(1, j).fill_(true);
    b.visible = visible;
    return b;
}

torch::Tensor predictorLoss(nn::Predictor& predictor, const Batch& b, const PredictorConfig& pc,
                            torch::Tensor* logitsOut) {
    torch::Tensor speaker = predictor->speakerEncoder()(b.audio, b.motion);
    if (b.speakerKeep.defined())  // the null speaker: zero features, as the Generator's
        speaker = speaker * b.speakerKeep;
    const torch::Tensor out = predictor(speaker, b.past, b.visible);
    if (logitsOut)
        *logitsOut = out;
    if (pc.noVq)
        return (out - b.target).abs().mean();
    return torch::nn::functional::cross_entropy(out, b.target);
}

std::pair<double, double> validatePredictor(nn::Predictor& predictor, const Data& data,
                                            const torch::Tensor& tokens,
                                            const PredictorConfig& pc) {
    torch::NoGradGuard noGrad;
    predictor->eval();
    const int64_t windows = data.listener.size(1) / kWindowFrames;
    double loss = 0, correct = 0, count = 0;
    int batches = 0;
    for (size_t b = 0; b < data.validation.size(); b += 32) {
        std::vector<int64_t> seq, k;
        for (size_t i = b; i < std::min(data.validation.size(), b + 32); ++i)
            for (int64_t t = pc.pastTokens; t < windows; ++t) {
                seq.push_back(data.validation[i]);
                k.push_back(t);
            }
        const Batch batch = makeBatch(data, tokens, pc, seq, k, pc.pastTokens);
        torch::Tensor logits;
        loss += predictorLoss(predictor, batch, pc, &logits).item<double>();
        ++batches;
        if (!pc.noVq) {
            correct += (logits.argmax(1) == batch.target).sum().item<double>();
            count += double(seq.size());
        }
    }
    predictor->train();
    return {batches ? loss / batches : 0.0, count > 0 ? correct / count : 0.0};
}

}  // namespace

Result<TrainSummary> trainModel(const TrainOptions& options, Progress& progress,
                                const std::function<void(const TrainReport&)>& onReport) {
    const auto runStart = Clock::now();
    ModelConfig config = options.config;
    LS_TRY(config.validate("config"));
    // Fail before any training if the output cannot be written (a lost checkpoint loses work).
    {
        const std::filesystem::path parent = std::filesystem::path(options.outPath).parent_path();
        if (!parent.empty())
            LS_TRY(makeDirectories(parent.string()));
        const std::string probe = options.outPath + ".probe";
        LS_TRY(writeFileAtomic(probe, std::string("probe")));
        std::remove(probe.c_str());
    }
    torch::set_num_threads(config.train.threads);
    torch::manual_seed(config.train.seed);

    std::shared_ptr<ModelBundle> bundle;
    std::string stage = "vq";
    int startStep = 0;
    if (!options.resumePath.empty()) {
        LS_ASSIGN_OR_RETURN(bundle, ModelBundle::load(options.resumePath));
        if (bundle->config().architectureJson() != config.architectureJson())
            return makeError(ErrorCode::Mismatch,
                             options.resumePath +
                                 ": was trained with another architecture than config '" +
                                 config.name + "'; pass the config it was trained with");
        const Json& training = bundle->state().training;
        stage = stringOr(training, "stage", "done");
        startStep = int(integerOr(training, "step", 0));
        if (stage != "vq" && stage != "predictor")
            return makeError(ErrorCode::InvalidArgument,
                             options.resumePath +
                                 ": holds a finished model, not a checkpoint; resume from "
                                 "the <out>.ckpt an interrupted run left, or start a new run");
        // The split must stay the one the stored normalisation stats were computed on.
        const TrainConfig& stored = bundle->config().train;
        if (stored.seed != config.train.seed ||
            stored.validationFraction != config.train.validationFraction)
            logWarning(options.resumePath +
                       ": keeping the checkpoint's seed and validation fraction");
        config.train.seed = stored.seed;
        config.train.validationFraction = stored.validationFraction;
        bundle->state().config.train = config.train;  // budgets and rates may change on resume
    } else {
        bundle = ModelBundle::create(config, config.train.seed);
    }
    nn::ModelState& state = bundle->state();
    Json vqSource;
    const bool reuseVq = options.resumePath.empty() && !options.vqFromPath.empty();
    if (reuseVq) {
        LS_ASSIGN_OR_RETURN(auto source, ModelBundle::load(options.vqFromPath));
        if (stringOr(source->trainingState(), "stage", "done") != "done")
            return makeError(
                ErrorCode::InvalidArgument,
                options.vqFromPath + ": is a checkpoint; --vq-from needs a finished bundle");
        if (source->config().toJson()["vq"] != config.toJson()["vq"])
            return makeError(ErrorCode::Mismatch,
                             options.vqFromPath + ": its VQ-VAE config differs from config '" +
                                 config.name + "'s; both need the same vq section");
        torch::NoGradGuard noGrad;
        auto from = nn::namedTensors(*source->state().vq);
        auto to = nn::namedTensors(*state.vq);
        if (from.size() != to.size())
            return makeError(ErrorCode::Mismatch,
                             options.vqFromPath + ": VQ-VAE tensors do not match the config");
        for (size_t i = 0; i < to.size(); ++i) {
            if (from[i].first != to[i].first ||
                !from[i].second.sizes().equals(to[i].second.sizes()))
                return makeError(ErrorCode::Mismatch, options.vqFromPath + ": VQ-VAE tensor " +
                                                          from[i].first + " does not match");
            to[i].second.copy_(from[i].second);
        }
        state.listenerStats = source->listenerStats();
        vqSource = {{"path", options.vqFromPath},
                    {"id", source->id()},
                    {"vq_steps", integerOr(source->provenance(), "vq_steps", 0)}};
        stage = "predictor";
    }
    LS_ASSIGN_OR_RETURN(Data data, loadData(options.dataDir, state, config.train,
                                            options.resumePath.empty(), reuseVq));

    const int batch = config.train.batchSize;
    const int vqTotal = options.maxSteps >= 0 ? std::min(options.maxSteps, config.train.vqSteps)
                                              : config.train.vqSteps;
    const int predTotal = options.maxSteps >= 0
                              ? std::min(options.maxSteps, config.train.predictorSteps)
                              : config.train.predictorSteps;
    const double budgetSeconds = options.maxMinutes > 0 ? options.maxMinutes * 60.0 : -1.0;
    const std::string checkpointPath = options.outPath + ".ckpt";
    TrainSummary summary;
    double previousWall = 0;
    double bestValidation = std::numeric_limits<double>::infinity();
    std::string bestBlob;  // the predictor at its best validation loss, serialised
    if (reuseVq) {
        std::set<int64_t> codes;
        summary.vqValidationLoss = validateVq(state.vq, data, int(config.vq.spanFrames), &codes);
        summary.codesUsed = int(codes.size());
        summary.vqSteps = 0;
        state.predictorPairedWith = nn::tensorHash(*state.vq);
    }
    if (!options.resumePath.empty()) {
        const Json progress = state.training.value("summary", Json::object());
        summary.vqSteps = int(integerOr(progress, "vq_steps", 0));
        summary.vqValidationLoss = numberOr(progress, "vq_validation_l1", 0.0);
        summary.codesUsed = int(integerOr(progress, "codes_used", 0));
        previousWall = numberOr(progress, "wall_seconds", 0.0);
        bestValidation = numberOr(state.training, "best_validation", bestValidation);
        if (auto it = state.blobs.find("predictor_best"); it != state.blobs.end())
            bestBlob = it->second;
    }
    const int64_t sequenceFrames = data.listener.size(1);
    if (sequenceFrames / kWindowFrames <= config.predictor.pastTokens)
        return makeError(ErrorCode::Shape,
                         options.dataDir + ": sequences of " + std::to_string(sequenceFrames) +
                             " frames are too short for " +
                             std::to_string(config.predictor.pastTokens) + " past windows");

    auto saveCheckpoint = [&](const std::string& stageName, int step,
                              torch::optim::Optimizer* optimizer) -> Status {
        const double wall =
            previousWall + std::chrono::duration<double>(Clock::now() - runStart).count();
        state.training = {{"stage", stageName},
                          {"step", step},
                          {"summary",
                           {{"vq_steps", summary.vqSteps},
                            {"vq_validation_l1", summary.vqValidationLoss},
                            {"codes_used", summary.codesUsed},
                            {"wall_seconds", wall}}}};
        if (std::isfinite(bestValidation))
            state.training["best_validation"] = bestValidation;
        if (stageName == "vq")
            state.predictorPairedWith = nn::tensorHash(*state.vq);
        state.blobs.clear();
        if (optimizer)
            state.blobs[stageName + "_optimizer"] = saveOptimizer(*optimizer);
        if (!bestBlob.empty())
            state.blobs["predictor_best"] = bestBlob;
        return bundle->save(checkpointPath);
    };
    const int reportEvery = std::max(1, config.train.validateEvery / 10);
    const int64_t span = config.vq.spanFrames, frames = data.listener.size(1);
    if (span > frames)
        return makeError(ErrorCode::Shape,
                         options.dataDir + ": sequences of " + std::to_string(frames) +
                             " frames are shorter than the VQ span of " + std::to_string(span));

    // Stage 1: the VQ-VAE.
    if (stage == "vq") {
        state.vq->train();
        nn::FusedAdamW optimizer(
            state.vq->parameters(),
            torch::optim::AdamWOptions(config.train.vqPeakLr).betas({0.9, 0.98}).eps(1e-9));
        if (auto it = state.blobs.find("vq_optimizer"); it != state.blobs.end())
            loadOptimizer(optimizer, it->second);
        Reporter reporter("vq", vqTotal, batch, onReport);
        torch::Tensor usage = torch::zeros({config.vq.codebookSize}, torch::kLong);
        const torch::Tensor lossWeights = nn::vqLossWeights(config.vq, state.listenerStats.std);
        const double stageBudget = budgetSeconds > 0 ? budgetSeconds / 2 : -1;
        int step = startStep;
        bool stop = false;
        while (step < vqTotal && !stop) {
            Rng rng(mixSeed(config.train.seed, uint64_t(step)));
            const size_t n = static_cast<size_t>(batch);
            std::vector<int64_t> seq(n), start(n);
            for (int b = 0; b < batch; ++b) {
                seq[size_t(b)] =
                    data.train[size_t(rng.uniformInt(0, int64_t(data.train.size()) - 1))];
                start[size_t(b)] = rng.uniformInt(0, frames - span);
            }
            setRate<torch::optim::AdamWOptions>(
                optimizer, noamRate(config.train.vqPeakLr, config.train.vqWarmupSteps, step + 1));
            const torch::Tensor x = gatherCrops(data.listener, seq, start, span);
            const nn::VqOutput out = state.vq(x);
            const torch::Tensor loss = nn::vqTrainingLoss(config.vq, out, x, lossWeights);
            nn::clearGradients(optimizer);
            loss.backward();
            optimizer.step();
            reporter.add(loss.item<double>());
            ++step;
            if (config.vq.restartEvery > 0) {
                usage.index_add_(0, out.indices.flatten(),
                                 torch::ones({out.indices.numel()}, torch::kLong));
                if (step % config.vq.restartEvery == 0) {
                    state.vq->quantizer()->restartDeadCodes(
                        usage, out.latents.detach().reshape({-1, config.vq.codeDim}));
                    usage.zero_();
                }
            }
            progress.update(step, vqTotal + predTotal, "vq");
            const bool cancelled = progress.isCancelled();
            const bool outOfTime = stageBudget > 0 && reporter.elapsed() > stageBudget;
            const bool validate =
                step % config.train.validateEvery == 0 || step == vqTotal || cancelled || outOfTime;
            const bool checkpoint = step % config.train.checkpointEvery == 0 || cancelled;
            double validation = -1;
            if (validate)
                validation = summary.vqValidationLoss =
                    validateVq(state.vq, data, int(span), nullptr);
            if (checkpoint)
                LS_TRY(saveCheckpoint("vq", step, &optimizer));
            if (validate || checkpoint || step % reportEvery == 0)
                reporter.emit(step, validation, checkpoint);
            if (cancelled) {
                summary.interrupted = true;
                summary.vqSteps = step;
                summary.wallSeconds =
                    std::chrono::duration<double>(Clock::now() - runStart).count();
                return summary;
            }
            stop = outOfTime;
        }
        summary.vqSteps = step;
        std::set<int64_t> codes;
        summary.vqValidationLoss = validateVq(state.vq, data, int(span), &codes);
        summary.codesUsed = int(codes.size());
        state.predictorPairedWith = nn::tensorHash(*state.vq);
        stage = "predictor";
        startStep = 0;
        state.blobs.erase("vq_optimizer");
        LS_TRY(saveCheckpoint("predictor", 0, nullptr));
    }

    // Stage 2: the predictor, VQ-VAE frozen.
    if (stage == "predictor") {
        state.vq->eval();
        for (auto& p : state.vq->parameters())
            p.set_requires_grad(false);
        torch::Tensor tokens;
        {
            torch::NoGradGuard noGrad;
            std::vector<torch::Tensor> parts;
            for (int64_t s = 0; s + span <= frames; s += span)
                parts.push_back(state.vq->encodeIndices(data.listener.narrow(1, s, span)));
            tokens = torch::cat(parts, 1);  // [N, windows]
        }
        const int64_t windows = tokens.size(1);
        const PredictorConfig& pc = config.predictor;
        if (windows <= pc.pastTokens)
            return makeError(ErrorCode::Shape, options.dataDir + ": sequences too short for " +
                                                   std::to_string(pc.pastTokens) + " past windows");
        state.predictor->train();
        torch::optim::Adam optimizer(
            state.predictor->parameters(),
            torch::optim::AdamOptions(config.train.predictorPeakLr).betas({0.9, 0.98}).eps(1e-9));
        if (auto it = state.blobs.find("predictor_optimizer"); it != state.blobs.end())
            loadOptimizer(optimizer, it->second);
        Reporter reporter("predictor", predTotal, batch, onReport);
        const double elapsedSoFar = std::chrono::duration<double>(Clock::now() - runStart).count();
        const double stageBudget = budgetSeconds > 0 ? budgetSeconds - elapsedSoFar : -1;
        // The predictor overfits small corpora: keep the weights of the best validation loss.
        double bestValidation = std::numeric_limits<double>::infinity();
        std::vector<torch::Tensor> best;
        auto snapshot = [&]() {
            best.clear();
            for (const auto& [name, t] : nn::namedTensors(*state.predictor))
                best.push_back(t.detach().clone());
        };
        int step = startStep;
        while (step < predTotal) {
            Rng rng(mixSeed(config.train.seed ^ 0x5eedull, uint64_t(step)));
            const size_t n = static_cast<size_t>(batch);
            std::vector<int64_t> seq(n), k(n);
            for (int b = 0; b < batch; ++b) {
                seq[size_t(b)] =
                    data.train[size_t(rng.uniformInt(0, int64_t(data.train.size()) - 1))];
                k[size_t(b)] = rng.uniformInt(pc.pastTokens, windows - 1);
            }
            const int mask = int(rng.uniformInt(0, 20));
            Batch examples = makeBatch(data, tokens, pc, seq, k, mask);
            if (pc.speakerDropout > 0) {
                std::vector<float> keep(n);
                for (float& x : keep)
                    x = rng.bernoulli(pc.speakerDropout) ? 0.0f : 1.0f;
                examples.speakerKeep = torch::tensor(keep).view({int64_t(n), 1, 1});
            }
            setRate<torch::optim::AdamOptions>(
                optimizer, noamRate(config.train.predictorPeakLr, config.train.predictorWarmupSteps,
                                    step + 1));
            const torch::Tensor loss = predictorLoss(state.predictor, examples, pc, nullptr);
            nn::clearGradients(optimizer);
            loss.backward();
            optimizer.step();
            reporter.add(loss.item<double>());
            ++step;
            progress.update(vqTotal + step, vqTotal + predTotal, "predictor");
            const bool cancelled = progress.isCancelled();
            const bool outOfTime = stageBudget > 0 && reporter.elapsed() > stageBudget;
            const bool validate = step % config.train.validateEvery == 0 || step == predTotal ||
                                  cancelled || outOfTime;
            const bool checkpoint = step % config.train.checkpointEvery == 0 || cancelled;
            double validation = -1;
            if (validate) {
                auto [loss, accuracy] = validatePredictor(state.predictor, data, tokens, pc);
                validation = summary.predictorValidationLoss = loss;
                summary.predictorValidationAccuracy = accuracy;
                if (loss < bestValidation) {
                    bestValidation = loss;
                    snapshot();
                }
            }
            if (checkpoint)
                LS_TRY(saveCheckpoint("predictor", step, &optimizer));
            if (validate || checkpoint || step % reportEvery == 0)
                reporter.emit(step, validation, checkpoint);
            if (cancelled) {
                summary.interrupted = true;
                summary.predictorSteps = step;
                summary.wallSeconds =
                    std::chrono::duration<double>(Clock::now() - runStart).count();
                return summary;
            }
            if (outOfTime)
                break;
        }
        summary.predictorSteps = step;
        if (!best.empty()) {
            torch::NoGradGuard noGrad;
            size_t i = 0;
            for (auto& [name, t] : nn::namedTensors(*state.predictor))
                t.copy_(best[i++]);
        }
        auto [loss, accuracy] = validatePredictor(state.predictor, data, tokens, pc);
        summary.predictorValidationLoss = loss;
        summary.predictorValidationAccuracy = accuracy;
    }

    summary.wallSeconds = std::chrono::duration<double>(Clock::now() - runStart).count();
    state.provenance = {{"data", options.dataDir},
                        {"command", options.command},
                        {"config", config.name},
                        {"vq_steps", summary.vqSteps},
                        {"predictor_steps", summary.predictorSteps},
                        {"wall_seconds", summary.wallSeconds + previousWall},
                        {"codes_used", summary.codesUsed},
                        {"vq_validation_l1", summary.vqValidationLoss},
                        {"predictor_validation_loss", summary.predictorValidationLoss},
                        {"predictor_validation_accuracy", summary.predictorValidationAccuracy},
                        {"commit", LS_GIT_COMMIT},
                        {"vq_from", vqSource.is_null() ? Json() : vqSource},
                        {"threads", config.train.threads},
                        {"seed", config.train.seed}};
    state.training = {{"stage", "done"}, {"step", summary.predictorSteps}};
    state.blobs.clear();
    state.vq->eval();
    state.predictor->eval();
    LS_TRY(bundle->save(options.outPath));
    std::error_code ec;
    std::remove(checkpointPath.c_str());
    return summary;
}

}  // namespace ls
