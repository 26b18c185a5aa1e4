#include "core/model/benchmark.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>

#include "core/base/rng.h"
#include "core/model/generator.h"
#include "core/model/modelbundle.h"
#include "core/model/nn/modelstate.h"

namespace ls {

namespace {

using Clock = std::chrono::steady_clock;

template <typename F>
double medianMs(int repeats, F&& f) {
    std::vector<double> t;
    f();  // warm-up
    for (int i = 0; i < repeats; ++i) {
        const auto start = Clock::now();
        f();
        t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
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
                                 std::shared_ptr<const ModelBundle> trained) {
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
        r.predictorForwardMs = medianMs(repeats, [&] {
            s.predictor(s.predictor->speakerEncoder()(audio, motion), past, visible);
        });
        // The reference's autoregressive step: decode the past, re-encode it, predict.
        r.fullStepMs = medianMs(repeats, [&] {
            const torch::Tensor decoded = s.vq->decodeIndices(idx);
            const torch::Tensor codes = s.vq->encodeIndices(decoded);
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
        const auto start = Clock::now();
        auto g = Generator::create(model, mel, &speaker, 1);
        (void)g->generate();
        (void)g->motion();
        r.generate60sSeconds = std::chrono::duration<double>(Clock::now() - start).count();
        std::vector<double> t;
        Rng rng(3);
        for (int i = 0; i < (quick ? 5 : 60); ++i) {
            const int k = int(rng.uniformInt(0, g->windowCount() - 1));
            const auto s0 = Clock::now();
            g->resample(k);
            (void)g->motion();
            t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - s0).count());
        }
        std::sort(t.begin(), t.end());
        r.resampleP50Ms = t[t.size() / 2];
        r.resampleP95Ms = t[std::min(t.size() - 1, size_t(double(t.size()) * 0.95))];
    }
    {
        const int steps = quick ? 2 : 10, batch = 32;
        s.vq->train();
        torch::optim::AdamW vqOpt(s.vq->parameters(), torch::optim::AdamWOptions(1e-4));
        const torch::Tensor x = torch::randn({batch, config.vq.spanFrames, 56});
        const double vqMs = medianMs(steps, [&] {
            const nn::VqOutput out = s.vq(x);
            const torch::Tensor loss = nn::motionL1Loss(out.reconstruction, x) + out.quantLoss;
            vqOpt.zero_grad();
            loss.backward();
            vqOpt.step();
        });
        r.vqTrainSequencesPerSecond = batch / (vqMs / 1000.0);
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
            pOpt.zero_grad();
            loss.backward();
            pOpt.step();
        });
        r.predictorTrainSequencesPerSecond = batch / (pMs / 1000.0);
    }
    r.peakRssMiB = peakRssMiB();
    return r;
}

}  // namespace ls
