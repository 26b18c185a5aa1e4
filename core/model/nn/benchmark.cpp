#include "core/model/benchmark.h"

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>

#include "core/base/rng.h"
#include "core/model/generator.h"
#include "core/model/modelbundle.h"
#include "core/model/nn/adamw.h"
#include "core/model/nn/modelstate.h"

namespace ls {

namespace {

// Milliseconds on the wall clock, or of this process's CPU time with `cpuTime` (for a shared
// machine: with one thread it leaves out the time other programs hold the cores).
bool g_cpuTime = false;
double nowMs() {
    timespec ts{};
    clock_gettime(g_cpuTime ? CLOCK_PROCESS_CPUTIME_ID : CLOCK_MONOTONIC, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

template <typename F>
double medianMs(int repeats, F&& f) {
    std::vector<double> t;
    f();  // warm-up
    for (int i = 0; i < repeats; ++i) {
        const double start = nowMs();
        f();
        t.push_back(nowMs() - start);
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

double peakRssMiB() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_maxrss / 1024.0;  // ru_maxrss is in KiB on Linux
}

}  // namespace

ModelBenchmark runModelBenchmark(const ModelConfig& config, int threads, bool quick,
                                 std::shared_ptr<const ModelBundle> trained, bool cpuTime,
                                 const BenchClip* clip) {
    g_cpuTime = cpuTime;
    torch::set_num_threads(threads);
    ModelBenchmark r;
    r.config = config.name;
    r.threads = threads;
    auto bundle = ModelBundle::create(config, 1);
    nn::ModelState& s = bundle->state();
    r.vqParamsMillions = nn::parameterCount(*s.vq) / 1e6;
    r.predictorParamsMillions = nn::parameterCount(*s.predictor) / 1e6;
    const int repeats = quick ? 3 : 30;
    const int64_t p = config.predictor.pastTokens, f = config.predictor.speakerFrames();
    {
        torch::NoGradGuard noGrad;
        s.vq->eval();
        s.predictor->eval();
        const torch::Tensor x = torch::randn({1, config.vq.spanFrames, 56});
        const torch::Tensor idx =
            torch::randint(0, config.vq.codebookSize, {1, config.vq.tokensPerSpan()});
        const torch::Tensor audio = torch::randn({1, 4 * f, 128}),
                            motion = torch::randn({1, f, 56});
        const torch::Tensor past = torch::randint(0, config.vq.codebookSize, {1, p});
        const torch::Tensor visible = torch::ones({1, p}, torch::kBool);
        r.vqEncode32Ms = medianMs(repeats, [&] { s.vq->encodeIndices(x); });
        r.vqDecode32Ms = medianMs(repeats, [&] { s.vq->decodeIndices(idx); });
        {
            const nn::VqDecoderRunners runner = s.vq->makeDecoderRunners();
            nn::SingleThreaded oneThread;
            r.vqDecodeSpanMs = medianMs(repeats, [&] { s.vq->decodeIndices(idx, &runner); });
        }
        r.predictorForwardMs = medianMs(repeats, [&] {
            s.predictor(s.predictor->speakerEncoder()(audio, motion), past, visible);
        });
        // The reference's autoregressive step: decode the past, re-encode it, predict.
        r.fullStepMs = medianMs(repeats, [&] {
            const torch::Tensor decoded = s.vq->decodeIndices(idx);
            torch::Tensor codes = s.vq->encodeIndices(decoded);
            // A past of another length than a span's tokens: the span's codes, repeated.
            if (codes.size(1) != p)
                codes = codes.repeat({1, (p + codes.size(1) - 1) / codes.size(1)}).narrow(1, 0, p);
            s.predictor(s.predictor->speakerEncoder()(audio, motion), codes, visible);
        });
    }
    {
        // 60 s of speaker input.
        const int frames = 1800;
        std::srand(1);
        const Eigen::MatrixXf mel = Eigen::MatrixXf::Random(4 * frames, 128) * 20.0f;
        MotionSequence speaker(frames);
        speaker.data().setRandom();
        std::shared_ptr<const ModelBundle> model = bundle;
        r.generationModel = "untrained";
        if (trained && trained->config().architectureJson() == config.architectureJson()) {
            model = trained;
            r.generationModel = trained->id();
        }
        // Twice: the first run in the process also pays for faulting in its working memory
        // (reported as the cold figure); the second is what a session's regenerations cost.
        auto timedRun = [&](double& seconds) {
            const double start = nowMs();
            auto generator = Generator::create(model, mel, &speaker, 1);
            (void)generator->generate();
            (void)generator->motion();
            seconds = (nowMs() - start) / 1000.0;
            return generator;
        };
        (void)timedRun(r.generate60sColdSeconds);
        auto g = timedRun(r.generate60sSeconds);
        const GeneratorProfile& prof = g->profile();
        r.windows = g->windowCount();
        r.spans = int(prof.spansDecoded);
        r.speakerEncodeMs = prof.speakerEncodeMs;
        r.stepMsPerWindow = prof.steps > 0 ? prof.stepMs / double(prof.steps) : 0;
        r.decodeMs = prof.decodeMs;
        r.decodeMsPerSpan = prof.spansDecoded > 0 ? prof.decodeMs / double(prof.spansDecoded) : 0;
        auto percentiles = [](std::vector<double> t, double& p50, double& p95) {
            std::sort(t.begin(), t.end());
            p50 = t[t.size() / 2];
            p95 = t[std::min(t.size() - 1, size_t(double(t.size()) * 0.95))];
        };
        const int edits = quick ? 5 : 60;
        // Resamples `edits` random windows of `gen` (drawn from `pick`), timing each with its
        // re-decoding.
        auto timeResamples = [&](Generator& gen, Rng& pick, int count) {
            std::vector<double> times;
            gen.resetProfile();
            for (int i = 0; i < count; ++i) {
                const int k = int(pick.uniformInt(0, gen.windowCount() - 1));
                const double s0 = nowMs();
                gen.resample(k);
                (void)gen.motion();
                times.push_back(nowMs() - s0);
            }
            return times;
        };
        Rng rng(3);
        std::vector<double> t = timeResamples(*g, rng, edits);
        percentiles(t, r.resampleP50Ms, r.resampleP95Ms);
        r.resampleStepsMean = double(g->profile().steps) / edits;
        r.resampleSpansMean = double(g->profile().spansDecoded) / edits;
        if (clip && model == trained) {
            auto c = Generator::create(model, clip->mel, &clip->speaker, 1);
            if (c.ok() && c->generate().ok()) {
                (void)c->motion();
                // More edits than on noise: how far a change runs varies more on speech.
                const int clipEdits = quick ? 5 : 300;
                Rng clipPick(3);
                std::vector<double> ct = timeResamples(*c, clipPick, clipEdits);
                percentiles(ct, r.clipResampleP50Ms, r.clipResampleP95Ms);
                r.clipResampleStepsMean = double(c->profile().steps) / clipEdits;
                r.clipResampleSpansMean = double(c->profile().spansDecoded) / clipEdits;
                double total = 0;
                for (double ms : ct)
                    total += ms;
                r.clipResampleMeanMs = total / clipEdits;
                r.clipResampleStepMs = c->profile().stepMs / clipEdits;
                r.clipResampleDecodeMs = c->profile().decodeMs / clipEdits;
                r.clipResampleAssembleMs = c->profile().assembleMs / clipEdits;
                r.clipLabel = clip->label;
            }
        }
        t.clear();
        const int pins = int(p);
        for (int i = 0; i < edits && g->windowCount() > pins + 1; ++i) {
            const int k = int(rng.uniformInt(0, g->windowCount() - pins - 1));
            for (int j = 1; j <= pins; ++j)
                g->setPinned(k + j, true);
            const double s0 = nowMs();
            g->resample(k);
            (void)g->motion();
            t.push_back(nowMs() - s0);
            for (int j = 1; j <= pins; ++j)
                g->setPinned(k + j, false);
        }
        if (!t.empty())
            percentiles(t, r.resampleBoundedP50Ms, r.resampleBoundedP95Ms);
    }
    {
        const int steps = quick ? 2 : 10, batch = 32;
        s.vq->train();
        // As the trainer does it (nn/trainer.cpp).
        nn::FusedAdamW vqOpt(s.vq->parameters(), torch::optim::AdamWOptions(1e-4));
        const torch::Tensor x = torch::randn({batch, config.vq.spanFrames, 56});
        const torch::Tensor lossWeights = nn::vqLossWeights(config.vq, s.listenerStats.std);
        std::vector<double> forward, backward, update;
        const double vqMs = medianMs(steps, [&] {
            const double t0 = nowMs();
            const nn::VqOutput out = s.vq(x);
            const torch::Tensor loss = nn::vqTrainingLoss(config.vq, out, x, lossWeights);
            const double t1 = nowMs();
            nn::clearGradients(vqOpt);
            loss.backward();
            const double t2 = nowMs();
            vqOpt.step();
            const double t3 = nowMs();
            forward.push_back(t1 - t0);
            backward.push_back(t2 - t1);
            update.push_back(t3 - t2);
        });
        r.vqTrainSequencesPerSecond = batch / (vqMs / 1000.0);
        auto median = [](std::vector<double> v) {
            std::sort(v.begin(), v.end());
            return v[v.size() / 2];
        };
        r.vqTrainForwardMs = median(forward);
        r.vqTrainBackwardMs = median(backward);
        r.vqTrainOptimizerMs = median(update);
        s.predictor->train();
        torch::optim::Adam pOpt(s.predictor->parameters(), torch::optim::AdamOptions(1e-4));
        const torch::Tensor audio = torch::randn({batch, 4 * f, 128}),
                            motion = torch::randn({batch, f, 56});
        const torch::Tensor past = torch::randint(0, config.vq.codebookSize, {batch, p});
        const torch::Tensor target = torch::randint(0, config.vq.codebookSize, {batch});
        const torch::Tensor visible = torch::ones({batch, p}, torch::kBool);
        const double pMs = medianMs(steps, [&] {
            const torch::Tensor logits =
                s.predictor(s.predictor->speakerEncoder()(audio, motion), past, visible);
            const torch::Tensor loss = config.predictor.noVq
                                           ? logits.abs().mean()
                                           : torch::nn::functional::cross_entropy(logits, target);
            nn::clearGradients(pOpt);
            loss.backward();
            pOpt.step();
        });
        r.predictorTrainSequencesPerSecond = batch / (pMs / 1000.0);
    }
    {
        // What this machine's matrix products reach (2048^3 float32, the thread count above).
        const torch::Tensor a = torch::randn({2048, 2048}), b = torch::randn({2048, 2048});
        const double flop = 2.0 * 2048.0 * 2048.0 * 2048.0;
        const double ms = medianMs(quick ? 1 : 5, [&] { (void)torch::mm(a, b); });
        r.gemmGflops = flop / (ms * 1e6);
        // The model's own products (nn::dense, nn::sgemm through oneDNN).
        const double denseMs = medianMs(quick ? 1 : 5, [&] { (void)nn::dense(a, b); });
        r.denseGflops = flop / (denseMs * 1e6);
    }
    r.peakRssMiB = peakRssMiB();
    return r;
}

}  // namespace ls
