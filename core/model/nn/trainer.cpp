#include "core/model/trainer.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "core/base/fileio.h"
#include "core/base/log.h"
#include "core/base/rng.h"
#include "core/model/modelbundle.h"
#include "core/model/nn/adamw.h"
#include "core/model/nn/collective.h"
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

// What one training run carries from stage to stage (and into its checkpoints).
struct Run {
    Run(const TrainOptions& o, Progress& p, const std::function<void(const TrainReport&)>& r)
        : options(o), progress(p), onReport(r), start(Clock::now()), config(o.config) {}

    const TrainOptions& options;
    Progress& progress;
    const std::function<void(const TrainReport&)>& onReport;
    const Clock::time_point start;
    ModelConfig config;
    std::shared_ptr<ModelBundle> bundle;
    std::string stage = "vq";  // the stage to run next: "vq", "predictor" or "done"
    int startStep = 0;         // of that stage (a resumed checkpoint's step)
    bool reuseVq = false;      // the VQ-VAE comes from options.vqFromPath
    Json vqSource;             // provenance of a reused VQ-VAE
    Data data;
    int vqTotal = 0, predictorTotal = 0;
    double budgetSeconds = -1;  // the whole run's wall-clock budget; < 0: none
    std::string checkpointPath;
    TrainSummary summary;
    double previousWall = 0;  // seconds spent by the runs this one resumes
    // The predictor at its best validation loss so far (it overfits small corpora); kept in
    // checkpoints so that a resumed run ends with the same weights as an uninterrupted one.
    double bestValidation = std::numeric_limits<double>::infinity();
    std::vector<torch::Tensor> best;
    // How often each code was chosen since the last dead-code restart (of the global batches),
    // and libtorch's generator (the restarts draw from it): kept in checkpoints so that a
    // resumed run restarts the same codes as an uninterrupted one.
    torch::Tensor vqUsage;
    // Data-parallel runs: the other processes; null when training alone.
    std::unique_ptr<nn::Collective> collective;
    std::unique_ptr<std::ofstream> stepLog;

    nn::ModelState& state() { return bundle->state(); }
    int rank() const { return collective ? collective->rank() : 0; }
    int worldSize() const { return collective ? collective->size() : 1; }
    // Rank 0 (or the only process) validates, reports, checkpoints and writes the bundle.
    bool leader() const { return rank() == 0; }
    double communicationSeconds() const {
        return collective ? collective->communicationSeconds() : 0.0;
    }
    int64_t exchanges() const { return collective ? collective->exchanges() : 0; }
    void logStep(const char* stage, int step, double loss, torch::nn::Module& module) {
        if (!stepLog)
            return;
        char text[64];
        std::snprintf(text, sizeof(text), "%.9g", loss);
        *stepLog << stage << ' ' << step << ' ' << text << ' ' << nn::tensorHash(module) << '\n';
        stepLog->flush();
    }
    double seconds() const { return std::chrono::duration<double>(Clock::now() - start).count(); }
};

// Fails before any training when the output cannot be written (a lost checkpoint loses work).
Status checkWritable(const std::string& outPath) {
    const std::filesystem::path parent = std::filesystem::path(outPath).parent_path();
    if (!parent.empty())
        LS_TRY(makeDirectories(parent.string()));
    const std::string probe = outPath + ".probe";
    LS_TRY(writeFileAtomic(probe, std::string("probe")));
    std::remove(probe.c_str());
    return {};
}

std::string saveTensors(const std::vector<torch::Tensor>& tensors) {
    torch::serialize::OutputArchive archive;
    for (size_t i = 0; i < tensors.size(); ++i)
        archive.write(std::to_string(i), tensors[i]);
    std::ostringstream out;
    archive.save_to(out);
    return out.str();
}

std::vector<torch::Tensor> loadTensors(const std::string& bytes, size_t count) {
    std::istringstream in(bytes);
    torch::serialize::InputArchive archive;
    archive.load_from(in);
    std::vector<torch::Tensor> tensors(count);
    for (size_t i = 0; i < count; ++i)
        archive.read(std::to_string(i), tensors[i]);
    return tensors;
}

// A new bundle, or the checkpoint options.resumePath with its stage, step and progress.
Status openBundle(Run& run) {
    const TrainOptions& options = run.options;
    if (options.resumePath.empty()) {
        run.bundle = ModelBundle::create(run.config, run.config.train.seed);
        return {};
    }
    LS_ASSIGN_OR_RETURN(run.bundle, ModelBundle::load(options.resumePath));
    if (run.bundle->config().architectureJson() != run.config.architectureJson())
        return makeError(ErrorCode::Mismatch,
                         options.resumePath +
                             ": was trained with another architecture than config '" +
                             run.config.name + "'; pass the config it was trained with");
    const Json& training = run.state().training;
    run.stage = stringOr(training, "stage", "done");
    run.startStep = int(integerOr(training, "step", 0));
    if (run.stage != "vq" && run.stage != "predictor")
        return makeError(ErrorCode::InvalidArgument,
                         options.resumePath +
                             ": holds a finished model, not a checkpoint; resume from "
                             "the <out>.ckpt an interrupted run left, or start a new run");
    // The split must stay the one the stored normalisation stats were computed on.
    const TrainConfig& stored = run.bundle->config().train;
    if (stored.seed != run.config.train.seed ||
        stored.validationFraction != run.config.train.validationFraction)
        logWarning(options.resumePath + ": keeping the checkpoint's seed and validation fraction");
    run.config.train.seed = stored.seed;
    run.config.train.validationFraction = stored.validationFraction;
    run.state().config.train = run.config.train;  // budgets and rates may change on resume

    const Json progress = training.value("summary", Json::object());
    run.summary.vqSteps = int(integerOr(progress, "vq_steps", 0));
    run.summary.vqValidationLoss = numberOr(progress, "vq_validation_l1", 0.0);
    run.summary.codesUsed = int(integerOr(progress, "codes_used", 0));
    run.previousWall = numberOr(progress, "wall_seconds", 0.0);
    try {
        if (auto it = run.state().blobs.find("vq_usage"); it != run.state().blobs.end())
            run.vqUsage = loadTensors(it->second, 1)[0];
        if (auto it = run.state().blobs.find("torch_rng"); it != run.state().blobs.end()) {
            auto generator = at::detail::getDefaultCPUGenerator();
            std::lock_guard<std::mutex> lock(generator.mutex());
            generator.set_state(loadTensors(it->second, 1)[0]);
        }
    } catch (const std::exception&) {
        return makeError(ErrorCode::Format, options.resumePath +
                                                ": its code usage or generator state is "
                                                "damaged; the checkpoint cannot resume");
    }
    if (run.vqUsage.defined() &&
        (run.vqUsage.dim() != 1 || run.vqUsage.size(0) != run.config.vq.codebookSize))
        return makeError(ErrorCode::Format,
                         options.resumePath + ": its code usage does not match the codebook");
    if (auto it = run.state().blobs.find("predictor_best"); it != run.state().blobs.end()) {
        run.bestValidation = numberOr(training, "best_validation", run.bestValidation);
        const auto names = nn::namedTensors(*run.state().predictor);
        try {
            run.best = loadTensors(it->second, names.size());
        } catch (const std::exception&) {
            run.best.clear();
        }
        bool fits = run.best.size() == names.size();
        for (size_t i = 0; fits && i < names.size(); ++i)
            fits = run.best[i].defined() && run.best[i].sizes().equals(names[i].second.sizes());
        if (!fits)
            return makeError(ErrorCode::Format,
                             options.resumePath +
                                 ": its best predictor weights (predictor_best) do not match the "
                                 "model; the checkpoint is damaged");
    }
    return {};
}

// --vq-from: the VQ-VAE (and the listener normalisation) of a finished bundle; training
// starts at the predictor.
Status reuseVq(Run& run) {
    const std::string& path = run.options.vqFromPath;
    LS_ASSIGN_OR_RETURN(auto source, ModelBundle::load(path));
    if (stringOr(source->trainingState(), "stage", "done") != "done")
        return makeError(ErrorCode::InvalidArgument,
                         path + ": is a checkpoint; --vq-from needs a finished bundle");
    if (source->config().toJson()["vq"] != run.config.toJson()["vq"])
        return makeError(ErrorCode::Mismatch, path + ": its VQ-VAE config differs from config '" +
                                                  run.config.name +
                                                  "'s; both need the same vq section");
    nn::ModelState& state = run.state();
    torch::NoGradGuard noGrad;
    auto from = nn::namedTensors(*source->state().vq);
    auto to = nn::namedTensors(*state.vq);
    if (from.size() != to.size())
        return makeError(ErrorCode::Mismatch, path + ": VQ-VAE tensors do not match the config");
    for (size_t i = 0; i < to.size(); ++i) {
        if (from[i].first != to[i].first || !from[i].second.sizes().equals(to[i].second.sizes()))
            return makeError(ErrorCode::Mismatch,
                             path + ": VQ-VAE tensor " + from[i].first + " does not match");
        to[i].second.copy_(from[i].second);
    }
    state.listenerStats = source->listenerStats();
    run.vqSource = {{"path", path},
                    {"id", source->id()},
                    {"vq_steps", integerOr(source->provenance(), "vq_steps", 0)}};
    run.stage = "predictor";
    return {};
}

// The data, normalised, and the step budgets; checks the sequences suit the config.
Status prepareData(Run& run) {
    const TrainOptions& options = run.options;
    LS_ASSIGN_OR_RETURN(run.data, loadData(options.dataDir, run.state(), run.config.train,
                                           options.resumePath.empty(), run.reuseVq));
    const TrainConfig& train = run.config.train;
    run.vqTotal = options.maxSteps >= 0 ? std::min(options.maxSteps, train.vqSteps) : train.vqSteps;
    run.predictorTotal = options.maxSteps >= 0 ? std::min(options.maxSteps, train.predictorSteps)
                                               : train.predictorSteps;
    run.budgetSeconds = options.maxMinutes > 0 ? options.maxMinutes * 60.0 : -1.0;
    run.checkpointPath = options.outPath + ".ckpt";
    const int64_t frames = run.data.listener.size(1);
    if (frames / kWindowFrames <= run.config.predictor.pastTokens)
        return makeError(ErrorCode::Shape,
                         options.dataDir + ": sequences of " + std::to_string(frames) +
                             " frames are too short for " +
                             std::to_string(run.config.predictor.pastTokens) + " past windows");
    if (run.config.vq.spanFrames > frames)
        return makeError(ErrorCode::Shape, options.dataDir + ": sequences of " +
                                               std::to_string(frames) +
                                               " frames are shorter than the VQ span of " +
                                               std::to_string(run.config.vq.spanFrames));
    if (run.reuseVq) {
        std::set<int64_t> codes;
        run.summary.vqValidationLoss =
            validateVq(run.state().vq, run.data, int(run.config.vq.spanFrames), &codes);
        run.summary.codesUsed = int(codes.size());
        run.summary.vqSteps = 0;
        run.state().predictorPairedWith = nn::tensorHash(*run.state().vq);
    }
    return {};
}

Status saveCheckpoint(Run& run, const std::string& stageName, int step,
                      torch::optim::Optimizer* optimizer) {
    nn::ModelState& state = run.state();
    state.training = {{"stage", stageName},
                      {"step", step},
                      {"summary",
                       {{"vq_steps", run.summary.vqSteps},
                        {"vq_validation_l1", run.summary.vqValidationLoss},
                        {"codes_used", run.summary.codesUsed},
                        {"wall_seconds", run.previousWall + run.seconds()}}}};
    if (stageName == "vq")
        state.predictorPairedWith = nn::tensorHash(*state.vq);
    state.blobs.clear();
    if (optimizer)
        state.blobs[stageName + "_optimizer"] = saveOptimizer(*optimizer);
    if (!run.best.empty()) {
        state.training["best_validation"] = run.bestValidation;
        state.blobs["predictor_best"] = saveTensors(run.best);
    }
    if (stageName == "vq" && run.vqUsage.defined())
        state.blobs["vq_usage"] = saveTensors({run.vqUsage});
    {
        auto generator = at::detail::getDefaultCPUGenerator();
        std::lock_guard<std::mutex> lock(generator.mutex());
        state.blobs["torch_rng"] = saveTensors({generator.get_state()});
    }
    return run.bundle->save(run.checkpointPath);
}

// Ends a cancelled run: the checkpoint is written, the summary says where it stopped.
TrainSummary interrupted(Run& run) {
    run.summary.interrupted = true;
    run.summary.wallSeconds = run.seconds();
    return run.summary;
}

// A data-parallel run lost a process during `stage`: rank 0 keeps the steps completed so far.
Error collectiveFailed(Run& run, const char* stage, int step, torch::optim::Optimizer* optimizer,
                       const nn::CollectiveFailure& failure) {
    std::string message = failure.what();
    if (run.leader()) {
        const Status saved = saveCheckpoint(run, stage, step, optimizer);
        message += saved.ok() ? "; the " + std::string(stage) + " stage's " + std::to_string(step) +
                                    " completed steps are saved in " + run.checkpointPath +
                                    " (continue with --resume " + run.checkpointPath + ")"
                              : "; saving a checkpoint failed too: " + saved.error().message;
    }
    return makeError(ErrorCode::Io, message);
}

// This process' share of a global batch of `batch`: [first, first + count).
struct Shard {
    int first = 0, count = 0;
};
Shard shardOf(const Run& run, int batch) {
    const int count = batch / run.worldSize();
    return {run.rank() * count, count};
}

template <typename T>
std::vector<T> slice(const std::vector<T>& all, Shard shard) {
    return std::vector<T>(all.begin() + shard.first, all.begin() + shard.first + shard.count);
}

// Stage 1: the VQ-VAE on listener motion. False when cancelled (checkpoint written).
Result<bool> trainVq(Run& run) {
    const ModelConfig& config = run.config;
    nn::ModelState& state = run.state();
    const Data& data = run.data;
    const int batch = config.train.batchSize;
    const Shard shard = shardOf(run, batch);
    const int64_t span = config.vq.spanFrames, frames = data.listener.size(1);
    const int reportEvery = std::max(1, config.train.validateEvery / 10);
    state.vq->train();
    nn::FusedAdamW optimizer(
        state.vq->parameters(),
        torch::optim::AdamWOptions(config.train.vqPeakLr).betas({0.9, 0.98}).eps(1e-9));
    if (auto it = state.blobs.find("vq_optimizer"); it != state.blobs.end())
        loadOptimizer(optimizer, it->second);
    Reporter reporter("vq", run.vqTotal, batch, run.onReport);
    if (!run.vqUsage.defined())
        run.vqUsage = torch::zeros({config.vq.codebookSize}, torch::kLong);
    torch::Tensor& usage = run.vqUsage;
    const torch::Tensor lossWeights = nn::vqLossWeights(config.vq, state.listenerStats.std);
    const double stageBudget = run.budgetSeconds > 0 ? run.budgetSeconds / 2 : -1;
    int step = run.startStep;
    bool stop = false;
    std::unique_ptr<nn::GradientSync> sync;
    try {
        if (run.collective) {
            run.collective->setActivity("vq stage");
            nn::broadcastModule(*run.collective, *state.vq, 0, "sharing rank 0's VQ-VAE");
            sync = std::make_unique<nn::GradientSync>(*run.collective, state.vq->parameters());
            run.summary.vqBytesPerStep = sync->bytesPerStep();
        }
        while (step < run.vqTotal && !stop) {
            const auto stepStart = Clock::now();
            const double communicationBefore = run.communicationSeconds();
            const int64_t exchangesBefore = run.exchanges();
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
            const torch::Tensor x =
                gatherCrops(data.listener, slice(seq, shard), slice(start, shard), span);
            nn::TrainingStep context;
            context.dropoutSeed = mixSeed(config.train.seed ^ 0xd0d0ull, uint64_t(step));
            context.firstSample = shard.first;
            context.reducer = run.collective.get();
            nn::VqOutput out;
            torch::Tensor loss;
            {
                nn::TrainingStepScope scope(context);
                out = state.vq(x);
                loss = nn::vqTrainingLoss(config.vq, out, x, lossWeights);
                nn::clearGradients(optimizer);
                (sync ? loss / double(run.worldSize()) : loss).backward();
            }
            double lossValue = loss.item<double>();
            // Reported before the stop requests are read (a Progress may cancel on a count).
            if (run.leader())
                run.progress.update(step + 1, run.vqTotal + run.predictorTotal, "vq");
            bool cancelled = run.progress.isCancelled();
            bool outOfTime = stageBudget > 0 && reporter.elapsed() > stageBudget;
            torch::Tensor used;  // this step's code counts
            if (config.vq.restartEvery > 0)
                used = torch::bincount(out.indices.flatten(), {}, config.vq.codebookSize);
            if (sync) {
                const auto agreed =
                    sync->reduce(lossValue / run.worldSize(), {cancelled, outOfTime},
                                 "the gradients of vq step " + std::to_string(step + 1),
                                 used.defined() ? used.to(torch::kFloat32) : torch::Tensor());
                lossValue = agreed.loss;
                cancelled = agreed.stop.cancel;
                outOfTime = agreed.stop.outOfTime;
                if (used.defined())
                    used = agreed.extra.round().to(torch::kLong);
            }
            optimizer.step();
            reporter.add(lossValue);
            ++step;
            if (config.vq.restartEvery > 0) {
                usage.add_(used);
                if (step % config.vq.restartEvery == 0) {
                    torch::Tensor latents =
                        out.latents.detach().reshape({-1, out.latents.size(-1)}).contiguous();
                    if (run.collective)
                        latents = run.collective->allGather(
                            latents, "the latents of vq step " + std::to_string(step));
                    state.vq->restartDeadCodes(usage, latents);
                    usage.zero_();
                }
            }
            run.summary.vqStepsRun++;
            run.summary.vqStepSeconds +=
                std::chrono::duration<double>(Clock::now() - stepStart).count();
            run.summary.vqCommunicationSeconds += run.communicationSeconds() - communicationBefore;
            run.summary.vqExchanges += run.exchanges() - exchangesBefore;
            run.logStep("vq", step, lossValue, *state.vq);
            const bool validate = run.leader() && (step % config.train.validateEvery == 0 ||
                                                   step == run.vqTotal || cancelled || outOfTime);
            const bool checkpoint =
                run.leader() && (step % config.train.checkpointEvery == 0 || cancelled);
            double validation = -1;
            if (validate)
                validation = run.summary.vqValidationLoss =
                    validateVq(state.vq, data, int(span), nullptr);
            if (checkpoint)
                LS_TRY(saveCheckpoint(run, "vq", step, &optimizer));
            if (run.leader() && (validate || checkpoint || step % reportEvery == 0))
                reporter.emit(step, validation, checkpoint);
            if (cancelled) {
                run.summary.vqSteps = step;
                return false;
            }
            stop = outOfTime;
        }
    } catch (const nn::CollectiveFailure& failure) {
        return collectiveFailed(run, "vq", step, &optimizer, failure);
    }
    run.summary.vqSteps = step;
    if (run.leader()) {
        std::set<int64_t> codes;
        run.summary.vqValidationLoss = validateVq(state.vq, data, int(span), &codes);
        run.summary.codesUsed = int(codes.size());
    }
    state.predictorPairedWith = nn::tensorHash(*state.vq);
    run.stage = "predictor";
    run.startStep = 0;
    state.blobs.erase("vq_optimizer");
    if (run.leader())
        LS_TRY(saveCheckpoint(run, "predictor", 0, nullptr));
    return true;
}

// The listener tokens of every sequence under the frozen VQ-VAE: [N, windows].
torch::Tensor encodeTokens(nn::VqVae& vq, const torch::Tensor& listener, int64_t span) {
    torch::NoGradGuard noGrad;
    std::vector<torch::Tensor> parts;
    for (int64_t s = 0; s + span <= listener.size(1); s += span)
        parts.push_back(vq->encodeIndices(listener.narrow(1, s, span)));
    return torch::cat(parts, 1);
}

// A [shard, 1, 1] mask of the global batch's n examples, each 0 with probability p (drawn for
// all n, in order, so every rank draws the same stream) and 1 otherwise.
torch::Tensor keepMask(Rng& rng, double p, size_t n, Shard shard) {
    std::vector<float> keep(n);
    for (float& x : keep)
        x = rng.bernoulli(p) ? 0.0f : 1.0f;
    return torch::tensor(slice(keep, shard)).view({int64_t(shard.count), 1, 1});
}

// Stage 2: the predictor, the VQ-VAE frozen; ends with the weights of the best validation
// loss. False when cancelled (checkpoint written).
Result<bool> trainPredictor(Run& run) {
    const ModelConfig& config = run.config;
    const PredictorConfig& pc = config.predictor;
    nn::ModelState& state = run.state();
    const Data& data = run.data;
    const int batch = config.train.batchSize;
    const Shard shard = shardOf(run, batch);
    const int reportEvery = std::max(1, config.train.validateEvery / 10);
    state.vq->eval();
    for (auto& p : state.vq->parameters())
        p.set_requires_grad(false);
    const torch::Tensor tokens = encodeTokens(state.vq, data.listener, config.vq.spanFrames);
    const int64_t windows = tokens.size(1);
    if (windows <= pc.pastTokens)
        return makeError(ErrorCode::Shape, run.options.dataDir + ": sequences too short for " +
                                               std::to_string(pc.pastTokens) + " past windows");
    state.predictor->train();
    torch::optim::Adam optimizer(
        state.predictor->parameters(),
        torch::optim::AdamOptions(config.train.predictorPeakLr).betas({0.9, 0.98}).eps(1e-9));
    if (auto it = state.blobs.find("predictor_optimizer"); it != state.blobs.end())
        loadOptimizer(optimizer, it->second);
    Reporter reporter("predictor", run.predictorTotal, batch, run.onReport);
    const double stageBudget = run.budgetSeconds > 0 ? run.budgetSeconds - run.seconds() : -1;
    int step = run.startStep;
    std::unique_ptr<nn::GradientSync> sync;
    try {
        if (run.collective) {
            run.collective->setActivity("predictor stage");
            nn::broadcastModule(*run.collective, *state.predictor, 0, "sharing rank 0's predictor");
            sync =
                std::make_unique<nn::GradientSync>(*run.collective, state.predictor->parameters());
            run.summary.predictorBytesPerStep = sync->bytesPerStep();
        }
        while (step < run.predictorTotal) {
            const auto stepStart = Clock::now();
            const double communicationBefore = run.communicationSeconds();
            const int64_t exchangesBefore = run.exchanges();
            Rng rng(mixSeed(config.train.seed ^ 0x5eedull, uint64_t(step)));
            const size_t n = static_cast<size_t>(batch);
            std::vector<int64_t> seq(n), k(n);
            for (int b = 0; b < batch; ++b) {
                seq[size_t(b)] =
                    data.train[size_t(rng.uniformInt(0, int64_t(data.train.size()) - 1))];
                k[size_t(b)] = rng.uniformInt(pc.pastTokens, windows - 1);
            }
            const int mask = int(rng.uniformInt(0, 20));
            Batch examples = makeBatch(data, tokens, pc, slice(seq, shard), slice(k, shard), mask);
            if (pc.speakerDropout > 0)
                examples.speakerKeep = keepMask(rng, pc.speakerDropout, n, shard);
            if (pc.speakerMotionDropout > 0)  // drawn after the above: p = 0 keeps the stream
                examples.motion =
                    examples.motion * keepMask(rng, pc.speakerMotionDropout, n, shard);
            setRate<torch::optim::AdamOptions>(
                optimizer, noamRate(config.train.predictorPeakLr, config.train.predictorWarmupSteps,
                                    step + 1));
            nn::TrainingStep context;
            context.dropoutSeed = mixSeed(config.train.seed ^ 0xd20ull, uint64_t(step));
            context.firstSample = shard.first;
            context.reducer = run.collective.get();
            torch::Tensor loss;
            {
                nn::TrainingStepScope scope(context);
                loss = predictorLoss(state.predictor, examples, pc, nullptr);
                nn::clearGradients(optimizer);
                (sync ? loss / double(run.worldSize()) : loss).backward();
            }
            double lossValue = loss.item<double>();
            if (run.leader())
                run.progress.update(run.vqTotal + step + 1, run.vqTotal + run.predictorTotal,
                                    "predictor");
            bool cancelled = run.progress.isCancelled();
            bool outOfTime = stageBudget > 0 && reporter.elapsed() > stageBudget;
            if (sync) {
                const auto agreed =
                    sync->reduce(lossValue / run.worldSize(), {cancelled, outOfTime},
                                 "the gradients of predictor step " + std::to_string(step + 1));
                lossValue = agreed.loss;
                cancelled = agreed.stop.cancel;
                outOfTime = agreed.stop.outOfTime;
            }
            optimizer.step();
            reporter.add(lossValue);
            ++step;
            run.summary.predictorStepsRun++;
            run.summary.predictorStepSeconds +=
                std::chrono::duration<double>(Clock::now() - stepStart).count();
            run.summary.predictorCommunicationSeconds +=
                run.communicationSeconds() - communicationBefore;
            run.summary.predictorExchanges += run.exchanges() - exchangesBefore;
            run.logStep("predictor", step, lossValue, *state.predictor);
            const bool validate =
                run.leader() && (step % config.train.validateEvery == 0 ||
                                 step == run.predictorTotal || cancelled || outOfTime);
            const bool checkpoint =
                run.leader() && (step % config.train.checkpointEvery == 0 || cancelled);
            double validation = -1;
            if (validate) {
                auto [loss, accuracy] = validatePredictor(state.predictor, data, tokens, pc);
                validation = run.summary.predictorValidationLoss = loss;
                run.summary.predictorValidationAccuracy = accuracy;
                if (loss < run.bestValidation) {
                    run.bestValidation = loss;
                    run.best.clear();
                    for (const auto& [name, t] : nn::namedTensors(*state.predictor))
                        run.best.push_back(t.detach().clone());
                }
            }
            if (checkpoint)
                LS_TRY(saveCheckpoint(run, "predictor", step, &optimizer));
            if (run.leader() && (validate || checkpoint || step % reportEvery == 0))
                reporter.emit(step, validation, checkpoint);
            if (cancelled) {
                run.summary.predictorSteps = step;
                return false;
            }
            if (outOfTime)
                break;
        }
    } catch (const nn::CollectiveFailure& failure) {
        return collectiveFailed(run, "predictor", step, &optimizer, failure);
    }
    run.summary.predictorSteps = step;
    if (!run.leader())
        return true;
    if (!run.best.empty()) {
        torch::NoGradGuard noGrad;
        size_t i = 0;
        for (auto& [name, t] : nn::namedTensors(*state.predictor))
            t.copy_(run.best[i++]);
    }
    auto [loss, accuracy] = validatePredictor(state.predictor, data, tokens, pc);
    run.summary.predictorValidationLoss = loss;
    run.summary.predictorValidationAccuracy = accuracy;
    return true;
}

// The finished bundle at options.outPath, with its provenance; the checkpoint goes.
Status writeBundle(Run& run) {
    const TrainOptions& options = run.options;
    TrainSummary& summary = run.summary;
    nn::ModelState& state = run.state();
    summary.wallSeconds = run.seconds();
    state.provenance = {{"data", options.dataDir},
                        {"command", options.command},
                        {"config", run.config.name},
                        {"vq_steps", summary.vqSteps},
                        {"predictor_steps", summary.predictorSteps},
                        {"wall_seconds", summary.wallSeconds + run.previousWall},
                        {"codes_used", summary.codesUsed},
                        {"vq_validation_l1", summary.vqValidationLoss},
                        {"predictor_validation_loss", summary.predictorValidationLoss},
                        {"predictor_validation_accuracy", summary.predictorValidationAccuracy},
                        {"commit", LS_GIT_COMMIT},
                        {"vq_from", run.vqSource.is_null() ? Json() : run.vqSource},
                        {"threads", run.config.train.threads},
                        {"world_size", run.worldSize()},
                        {"seed", run.config.train.seed}};
    state.training = {{"stage", "done"}, {"step", summary.predictorSteps}};
    state.blobs.clear();
    state.vq->eval();
    state.predictor->eval();
    LS_TRY(run.bundle->save(options.outPath));
    std::remove(run.checkpointPath.c_str());
    return {};
}

}  // namespace

Result<TrainSummary> trainModel(const TrainOptions& options, Progress& progress,
                                const std::function<void(const TrainReport&)>& onReport) {
    Run run(options, progress, onReport);
    LS_TRY(run.config.validate("config"));
    const WorldOptions& world = options.world;
    if (world.size > 1 && run.config.train.batchSize % world.size != 0)
        return makeError(ErrorCode::InvalidArgument,
                         "the batch of " + std::to_string(run.config.train.batchSize) +
                             " sequences does not divide among " + std::to_string(world.size) +
                             " ranks; choose a world size that divides it");
    if (world.rank == 0)
        LS_TRY(checkWritable(options.outPath));
    torch::set_num_threads(run.config.train.threads);
    torch::manual_seed(run.config.train.seed);
    if (world.size > 1) {
        LS_ASSIGN_OR_RETURN(run.collective, nn::Collective::join(world));
    }
    if (!options.stepLogPath.empty()) {
        const std::string path = options.stepLogPath + ".rank" + std::to_string(world.rank);
        run.stepLog = std::make_unique<std::ofstream>(path, std::ios::app);
        if (!*run.stepLog)
            return makeError(ErrorCode::Io, path + ": cannot write the step log");
    }
    run.summary.worldSize = run.worldSize();
    run.summary.batchSize = run.config.train.batchSize;
    LS_TRY(openBundle(run));
    run.reuseVq = options.resumePath.empty() && !options.vqFromPath.empty();
    if (run.reuseVq)
        LS_TRY(reuseVq(run));
    LS_TRY(prepareData(run));
    if (run.stage == "vq") {
        LS_ASSIGN_OR_RETURN(const bool finished, trainVq(run));
        if (!finished)
            return interrupted(run);
    }
    if (run.stage == "predictor") {
        LS_ASSIGN_OR_RETURN(const bool finished, trainPredictor(run));
        if (!finished)
            return interrupted(run);
    }
    if (run.leader())
        LS_TRY(writeBundle(run));
    else
        run.summary.wallSeconds = run.seconds();
    return run.summary;
}

}  // namespace ls
