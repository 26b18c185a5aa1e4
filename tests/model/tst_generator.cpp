#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "core/model/codebook.h"
#include "core/model/generator.h"
#include "core/model/modelbundle.h"
#include "core/model/nn/modelstate.h"
#include "tests/testutil.h"

using namespace ls;

namespace {

// The shipped default model when present (it is committed), else an untrained tiny one.
std::shared_ptr<const ModelBundle> testModel() {
    static std::shared_ptr<const ModelBundle> model = []() -> std::shared_ptr<const ModelBundle> {
        auto shipped = ModelBundle::load(std::string(LS_SOURCE_DIR) + "/models/studio.lsm");
        if (shipped.ok())
            return *shipped;
        ModelConfig c = ModelConfig::studio();
        c.vq.layers = 1;
        auto b = ModelBundle::create(c, 11);
        b->state().vq->eval();
        b->state().predictor->eval();
        return b;
    }();
    return model;
}

struct Clip {
    Eigen::MatrixXf mel;
    MotionSequence speaker;
};

Clip clip(int frames, unsigned seed) {
    std::srand(seed);
    Clip c{Eigen::MatrixXf::Random(4 * frames, 128) * 20.0f -
               Eigen::MatrixXf::Constant(4 * frames, 128, 40.0f),
           MotionSequence(frames)};
    for (int t = 0; t < frames; ++t)
        c.speaker.data()(t, 0) = float(std::sin(t * 0.3));
    return c;
}

Generator make(const Clip& c, uint64_t seed) {
    auto g = Generator::create(testModel(), c.mel, &c.speaker, seed);
    EXPECT_TRUE(g.ok()) << g.error().message;
    EXPECT_TRUE(g->generate().ok());
    return std::move(*g);
}

std::vector<int> codes(const Generator& g) {
    std::vector<int> out;
    for (const TokenEntry& e : g.tokens())
        out.push_back(e.code);
    return out;
}

}  // namespace

TEST(Generator, DeterministicForTheSameInputsAndSeeds) {
    const Clip c = clip(300, 1);
    Generator a = make(c, 7), b = make(c, 7), other = make(c, 8);
    EXPECT_EQ(a.windowCount(), 38);  // ceil(300 / 8)
    EXPECT_EQ(codes(a), codes(b));
    EXPECT_EQ(a.motion().frames(), 300);
    EXPECT_EQ(a.motion().data(), b.motion().data());
    EXPECT_NE(codes(a), codes(other));
    for (const TokenEntry& e : a.tokens()) {
        EXPECT_GE(e.code, 0);
        EXPECT_GT(e.probability, 0.0f);
    }
    const std::vector<float> p = a.distribution(5);
    double sum = 0;
    for (float v : p)
        sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-4);
    EXPECT_TRUE(a.motion().checkFinite("motion").ok());
}

TEST(Generator, ResampleMatchesAFullRederivationAndKeepsPins) {
    const Clip c = clip(400, 2);
    Generator g = make(c, 3);
    // Broad sampling: on this made-up clip the trained model is confident enough that its
    // nucleus at top-p 0.9 holds a single code in most windows, and those never resample.
    const SamplingParams broad{1.5, 1.0};
    g.setSampling(0, g.windowCount(), broad);
    const std::vector<int> before = codes(g);
    g.setPinned(20, true);
    // The window before the pin whose distribution is flattest: a trained model's nucleus can
    // hold a single code for some windows, and resampling those never changes them.
    int k = 5;
    float flattest = 2.0f;
    for (int w = 5; w < 18; ++w) {
        const std::vector<float> p = g.distribution(w);
        const float top = *std::max_element(p.begin(), p.end());
        if (top < flattest) {
            flattest = top;
            k = w;
        }
    }
    std::vector<int> changed;
    for (int attempt = 0; attempt < 50 && changed.empty(); ++attempt)
        changed = g.resample(k);
    ASSERT_FALSE(changed.empty()) << "resampling never changed window " << k << " (top p "
                                  << flattest << ")";
    EXPECT_EQ(g.tokens()[20].code, before[20]) << "a pinned window changed";
    for (int w = 0; w < k; ++w)
        EXPECT_EQ(g.tokens()[size_t(w)].code, before[size_t(w)]) << "window " << w;
    // Early stopping must give exactly what re-deriving everything from the same seeds gives.
    auto fresh = Generator::create(testModel(), c.mel, &c.speaker, 3);
    ASSERT_TRUE(fresh.ok());
    fresh->setSampling(0, fresh->windowCount(), broad);
    for (int w = 0; w < g.windowCount(); ++w) {
        TokenEntry e = g.tokens()[size_t(w)];
        e.code = -1;
        fresh->restoreWindow(w, e);
    }
    TokenEntry pinned = g.tokens()[20];
    fresh->restoreWindow(20, pinned);
    ASSERT_TRUE(fresh->generate().ok());
    EXPECT_EQ(codes(*fresh), codes(g));
    EXPECT_TRUE(g.resample(20).empty()) << "a pinned window resampled";
}

TEST(Generator, SetTokenTakesAndSampling) {
    const Clip c = clip(200, 3);
    Generator g = make(c, 4);
    const int code = (g.tokens()[6].code + 1) % g.bundle().config().vq.codebookSize;
    g.setToken(6, code);
    EXPECT_EQ(g.tokens()[6].code, code);
    EXPECT_TRUE(g.tokens()[6].pinned);
    EXPECT_EQ(g.tokens()[6].origin, TokenOrigin::Manual);

    const std::vector<int> before = codes(g);
    const std::vector<Take> takes = g.takes(12, 4);
    ASSERT_EQ(takes.size(), 4u);
    EXPECT_EQ(codes(g), before) << "takes must not commit anything";
    EXPECT_EQ(g.takes(12, 4)[2].code, takes[2].code) << "takes are deterministic";
    g.applyTake(12, takes[1]);
    EXPECT_EQ(g.tokens()[12].code, takes[1].code);
    EXPECT_TRUE(g.tokens()[12].pinned);
    EXPECT_EQ(g.tokens()[12].origin, TokenOrigin::Take);

    // Near-zero temperature is greedy: every unpinned window takes its most likely code.
    g.setSampling(0, g.windowCount(), SamplingParams{1e-3, 0.9});
    for (int w = 0; w < g.windowCount(); ++w) {
        if (g.tokens()[size_t(w)].pinned)
            continue;
        const std::vector<float> p = g.distribution(w);
        EXPECT_EQ(g.tokens()[size_t(w)].code,
                  int(std::max_element(p.begin(), p.end()) - p.begin()));
    }
}

TEST(Generator, CrossFadeLeavesNoSeamsAtWindowBoundaries) {
    const Clip c = clip(900, 4);
    Generator g = make(c, 9);
    const MotionMatrix& m = g.motion().data();
    double boundary = 0, inside = 0;
    int nb = 0, ni = 0;
    for (int t = 1; t < m.rows(); ++t) {
        const double jump = (m.row(t) - m.row(t - 1)).norm();
        if (t % kWindowFrames == 0) {
            boundary += jump;
            ++nb;
        } else {
            inside += jump;
            ++ni;
        }
    }
    boundary /= nb;
    inside /= ni;
    std::printf(
        "mean frame-to-frame jump: %.5f at window boundaries, %.5f inside windows (ratio %.2f)\n",
        boundary, inside, boundary / inside);
    EXPECT_LT(boundary, 1.5 * inside);
}

TEST(Generator, ModelsThatNeedSpeakerMotionSaySo) {
    const Clip c = clip(64, 5);
    auto g = Generator::create(testModel(), c.mel, nullptr, 1);
    if (testModel()->config().predictor.speakerInput == SpeakerInput::Audio)
        GTEST_SKIP() << "audio-only model";
    ASSERT_FALSE(g.ok());
    EXPECT_EQ(g.error().code, ErrorCode::NotFound);
    EXPECT_NE(g.error().message.find("audio-only"), std::string::npos);
    Eigen::MatrixXf bad = c.mel;
    bad(3, 3) = std::nanf("");
    EXPECT_FALSE(Generator::create(testModel(), bad, &c.speaker, 1).ok());
    const MotionSequence longer(400);
    auto mismatch = Generator::create(testModel(), c.mel, &longer, 1);
    ASSERT_FALSE(mismatch.ok());
    EXPECT_EQ(mismatch.error().code, ErrorCode::Mismatch);
}

TEST(Generator, AudioOnlyVariantNeedsNoSpeakerMotion) {
    ModelConfig cfg = ModelConfig::studio();
    cfg.vq.layers = 1;
    cfg.predictor.speakerInput = SpeakerInput::Audio;
    auto bundle = ModelBundle::create(cfg, 2);
    bundle->state().vq->eval();
    bundle->state().predictor->eval();
    const Clip c = clip(100, 6);
    auto g = Generator::create(bundle, c.mel, nullptr, 1);
    ASSERT_TRUE(g.ok()) << g.error().message;
    ASSERT_TRUE(g->generate().ok());
    EXPECT_EQ(g->motion().frames(), 100);
}

TEST(Generator, HandEditsMatchAFullRederivation) {
    const Clip c = clip(400, 7);
    for (int k : {3, 10, 25}) {
        Generator g = make(c, 12);
        const int code = (g.tokens()[size_t(k)].code + 5) % g.bundle().config().vq.codebookSize;
        g.setToken(k, code);
        const std::vector<Take> takes = g.takes(k + 6, 3);
        g.applyTake(k + 6, takes[2]);
        EXPECT_EQ(g.tokens()[size_t(k + 6)].code, takes[2].code)
            << "the previewed code is the one committed";
        auto fresh = Generator::create(testModel(), c.mel, &c.speaker, 12);
        ASSERT_TRUE(fresh.ok());
        for (int w : {k, k + 6})
            fresh->restoreWindow(w, g.tokens()[size_t(w)]);
        ASSERT_TRUE(fresh->generate().ok());
        EXPECT_EQ(codes(*fresh), codes(g)) << "edit at window " << k;
        // Bit-identical motion: an edit re-decodes its own spans afterwards, the fresh generator
        // decodes every span while it steps.
        EXPECT_TRUE(fresh->motion().data() == g.motion().data()) << "edit at window " << k;
    }
}

// generate() decodes spans while it steps: a generation cancelled part-way leaves the rest of the
// clip to be decoded on demand, and generating again gives the same tokens and motion, bit for
// bit, as one uninterrupted run.
// Unguided steps run on one thread while a second decodes the spans whose windows are final;
// guided ones take both threads and leave the decoding to motion(). Either way a cancelled
// generation resumes to an uninterrupted one's tokens and motion, bit for bit.
TEST(Generator, CancelledGenerationResumesToTheSameMotion) {
    const Clip c = clip(600, 3);
    ModelConfig tinyConfig = ModelConfig::studio();
    tinyConfig.vq.layers = 1;
    std::shared_ptr<ModelBundle> tiny = ModelBundle::create(tinyConfig, 11);
    tiny->state().vq->eval();
    tiny->state().predictor->eval();
    for (const std::shared_ptr<const ModelBundle>& model :
         {testModel(), std::shared_ptr<const ModelBundle>(tiny)}) {
        auto whole = Generator::create(model, c.mel, &c.speaker, 21);
        ASSERT_TRUE(whole.ok());
        ASSERT_TRUE(whole->generate().ok());
        const bool guided =
            whole->sampling(0).guidance != 1.0 && model->config().predictor.hasNullSpeaker();
        for (int64_t at : {0, 8, 40}) {
            auto g = Generator::create(model, c.mel, &c.speaker, 21);
            ASSERT_TRUE(g.ok());
            test::CancelAfter cancel(at);
            const Status s = g->generate(cancel);
            ASSERT_FALSE(s.ok());
            EXPECT_EQ(s.error().code, ErrorCode::Cancelled);
            if (guided) {  // nothing decoded yet
                EXPECT_EQ(g->profile().spansDecoded, 0) << "cancelled at " << at;
            } else if (at >= 40) {  // the spans whose windows were final were decoded meanwhile
                EXPECT_GT(g->profile().spansDecoded, 0) << "cancelled at " << at;
            }
            EXPECT_EQ(g->motion().frames(), 600)
                << "motion of a partial generation, cancelled at " << at;
            ASSERT_TRUE(g->generate().ok());
            EXPECT_EQ(codes(*g), codes(*whole)) << "cancelled at " << at;
            EXPECT_TRUE(g->motion().data() == whole->motion().data()) << "cancelled at " << at;
        }
    }
}

TEST(Generator, RoundTripPerformanceDecodesTheEncodedTokensAsGenerationDoes) {
    // A listener performance of 100 frames: 3 whole spans (96 frames) are encoded, the last 4
    // frames hold the last decoded one.
    MotionSequence listener(100);
    for (int t = 0; t < listener.frames(); ++t) {
        listener.data()(t, 50) = 0.08f * float(std::sin(t * 0.5));
        listener.data()(t, 1) = t > 40 && t < 70 ? 1.0f : 0.0f;
    }
    const auto model = testModel();
    auto round = roundTripPerformance(model, listener);
    ASSERT_TRUE(round.ok()) << round.error().message;
    ASSERT_EQ(round->frames(), listener.frames());
    EXPECT_TRUE(round->checkFinite("round trip").ok());
    EXPECT_EQ(round->data().row(99), round->data().row(95));

    // The same as a generator with every window pinned to the encoded codes.
    auto codes = encodeMotion(*model, listener);
    ASSERT_TRUE(codes.ok());
    ASSERT_EQ(codes->size(), 12u);
    Clip c = clip(96, 5);
    auto g = Generator::create(model, c.mel, &c.speaker, 3);
    ASSERT_TRUE(g.ok());
    for (int k = 0; k < g->windowCount(); ++k)
        g->setToken(k, (*codes)[size_t(k)]);
    EXPECT_TRUE(g->motion().data().isApprox(round->data().topRows(96), 1e-5f));

    MotionSequence tooShort(20);
    EXPECT_FALSE(roundTripPerformance(model, tooShort).ok());
}

// Classifier-free guidance: at scale 0 the distribution is the null speaker's (the same for any
// speaker), at 1 the plain conditional one, and above 1 it moves further from the null.
TEST(Generator, GuidanceBlendsTheSpeakerAndTheNullSpeaker) {
    ModelConfig cfg = ModelConfig::studio();
    cfg.vq.layers = 1;
    cfg.predictor.speakerDropout = 0.2;
    auto bundle = ModelBundle::create(cfg, 5);
    bundle->state().vq->eval();
    bundle->state().predictor->eval();
    const Clip a = clip(120, 1), b = clip(120, 2);
    auto distributionAt = [&](const Clip& c, double guidance, int k) {
        auto g = Generator::create(bundle, c.mel, &c.speaker, 3);
        EXPECT_TRUE(g.ok()) << g.error().message;
        SamplingParams p = g->sampling(0);
        EXPECT_EQ(p.guidance, 1.0);  // the config's default
        p.guidance = guidance;
        g->setSampling(0, g->windowCount(), p);
        EXPECT_EQ(g->sampling(k).guidance, guidance);
        return g->distribution(k);
    };
    // Window 0 has no past: at guidance 0 only the position rows remain, whatever the speaker.
    const std::vector<float> nullA = distributionAt(a, 0.0, 0), nullB = distributionAt(b, 0.0, 0);
    ASSERT_EQ(nullA.size(), nullB.size());
    for (size_t i = 0; i < nullA.size(); ++i)
        EXPECT_NEAR(nullA[i], nullB[i], 1e-6);
    const std::vector<float> plainA = distributionAt(a, 1.0, 0), plainB = distributionAt(b, 1.0, 0);
    double plainGap = 0, nullGap = 0, guidedGap = 0;
    const std::vector<float> guidedA = distributionAt(a, 3.0, 0);
    for (size_t i = 0; i < plainA.size(); ++i) {
        plainGap += std::abs(plainA[i] - plainB[i]);
        nullGap += std::abs(plainA[i] - nullA[i]);
        guidedGap += std::abs(guidedA[i] - nullA[i]);
    }
    EXPECT_GT(plainGap, 1e-4);  // the speaker matters at guidance 1
    EXPECT_GT(nullGap, 1e-4);
    EXPECT_GT(guidedGap, nullGap);  // and more at guidance 3
    // The same speaker, seeds and guidance: the same tokens.
    auto run = [&](double guidance) {
        auto g = Generator::create(bundle, a.mel, &a.speaker, 9);
        SamplingParams p = g->sampling(0);
        p.guidance = guidance;
        g->setSampling(0, g->windowCount(), p);
        EXPECT_TRUE(g->generate().ok());
        return codes(*g);
    };
    EXPECT_EQ(run(2.0), run(2.0));
}

TEST(Generator, HeldClipEdgesStartFromAListenerAtRestBesideTheFirstFrame) {
    // A clip of one speaker frame throughout. With held edges the context before the clip is that
    // frame and a listener at rest, so window 0 is predicted exactly as window 4 is once windows
    // 0-3 hold the rest code. Mean edges (sessions 1-22) give window 0 another distribution.
    const int frames = 80;
    Clip still{Eigen::MatrixXf::Constant(4 * frames, 128, -30.0f), MotionSequence(frames)};
    for (int t = 0; t < frames; ++t)
        still.speaker.data()(t, 0) = 0.4f;
    std::vector<float> firstHeld;
    for (const ClipEdges edges : {ClipEdges::Held, ClipEdges::Mean}) {
        ModelConfig c = ModelConfig::studio();
        c.vq.layers = 1;
        c.clipEdges = edges;
        const auto bundle = ModelBundle::create(c, 11);  // the same weights for both
        auto g = Generator::create(bundle, still.mel, &still.speaker, 3);
        ASSERT_TRUE(g.ok()) << g.error().message;
        const std::vector<float> first = g->distribution(0);
        if (edges == ClipEdges::Mean) {
            EXPECT_EQ(g->restCode(), -1);
            float diff = 0;
            for (size_t i = 0; i < first.size(); ++i)
                diff = std::max(diff, std::abs(first[i] - firstHeld[i]));
            EXPECT_GT(diff, 1e-4f);
            continue;
        }
        const int rest = g->restCode();
        ASSERT_GE(rest, 0);
        ASSERT_LT(rest, c.vq.codebookSize);
        for (int w = 0; w < 4; ++w)
            g->setToken(w, rest);
        const std::vector<float> later = g->distribution(4);
        ASSERT_EQ(first.size(), later.size());
        for (size_t i = 0; i < first.size(); ++i)
            EXPECT_NEAR(first[i], later[i], 1e-5f) << "code " << i;
        firstHeld = first;
    }
    // The config key, and a bad value named.
    const auto mean = ModelConfig::fromJson(Json{{"sampling", {{"clip_edges", "mean"}}}}, "e.json");
    ASSERT_TRUE(mean.ok()) << mean.error().message;
    EXPECT_EQ(mean->clipEdges, ClipEdges::Mean);
    EXPECT_EQ(ModelConfig::studio().clipEdges, ClipEdges::Held);
    const auto back = ModelConfig::fromJson(mean->toJson(), "back");
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back->clipEdges, ClipEdges::Mean);
    const auto bad = ModelConfig::fromJson(Json{{"sampling", {{"clip_edges", "zero"}}}}, "e.json");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("e.json.sampling.clip_edges"), std::string::npos);
    EXPECT_NE(bad.error().message.find("\"zero\""), std::string::npos);
}

// Factored codes: a window's (guided) distribution is a head distribution times a face
// distribution, and sampling.face_temperature_scale s tempers the face one alone: its face
// marginal is the s = 1 marginal to the power 1/s, renormalised; the head marginal stays as it
// was, and so does the head code drawn for window 0 (head and face are drawn apart, pickCode).
TEST(Generator, FactoredCodesDrawTheFaceAtItsOwnTemperature) {
    const Clip c = clip(64, 4);
    const int heads = 8, faces = 4;
    std::vector<std::vector<double>> headMarginal, faceMarginal;
    std::vector<std::vector<int>> tracks;
    for (const double scale : {1.0, 2.0}) {
        ModelConfig config = ModelConfig::studio();
        config.vq.layers = 1;
        config.vq.codebookSize = heads * faces;
        config.vq.faceCodes = faces;
        config.faceTemperatureScale = scale;
        config.predictor.speakerDropout = 0.2;  // a null speaker, so the guided path runs
        config.sampling.guidance = 2.0;
        ASSERT_TRUE(config.validate("c").ok());
        const auto bundle = ModelBundle::create(config, 11);  // the same weights for both
        auto g = Generator::create(bundle, c.mel, &c.speaker, 3);
        ASSERT_TRUE(g.ok()) << g.error().message;
        ASSERT_TRUE(g->generate().ok());
        const std::vector<float> p = g->distribution(0);  // the same past (at rest) for both
        ASSERT_EQ(int(p.size()), heads * faces);
        std::vector<double> h(heads, 0.0), f(faces, 0.0);
        for (int i = 0; i < heads; ++i)
            for (int j = 0; j < faces; ++j) {
                h[size_t(i)] += p[size_t(i * faces + j)];
                f[size_t(j)] += p[size_t(i * faces + j)];
            }
        for (int i = 0; i < heads; ++i)  // a product of its marginals
            for (int j = 0; j < faces; ++j)
                EXPECT_NEAR(p[size_t(i * faces + j)], h[size_t(i)] * f[size_t(j)], 1e-5);
        headMarginal.push_back(h);
        faceMarginal.push_back(f);
        tracks.push_back(codes(*g));
    }
    EXPECT_EQ(tracks[0][0] / faces, tracks[1][0] / faces) << "window 0's head code";
    EXPECT_NE(tracks[0], tracks[1]) << "the face codes follow their temperature";
    for (int i = 0; i < heads; ++i)
        EXPECT_NEAR(headMarginal[1][size_t(i)], headMarginal[0][size_t(i)], 1e-5);
    double sum = 0;
    for (double v : faceMarginal[0])
        sum += std::sqrt(v);
    double moved = 0;
    for (int j = 0; j < faces; ++j) {
        EXPECT_NEAR(faceMarginal[1][size_t(j)], std::sqrt(faceMarginal[0][size_t(j)]) / sum, 1e-5);
        moved = std::max(moved, std::abs(faceMarginal[1][size_t(j)] - faceMarginal[0][size_t(j)]));
    }
    EXPECT_GT(moved, 1e-3) << "the face distribution is flatter at twice the temperature";

    const auto bad =
        ModelConfig::fromJson(Json{{"sampling", {{"face_temperature_scale", 0.0}}}}, "s.json");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("s.json.sampling.face_temperature_scale"),
              std::string::npos);
    const auto novq = ModelConfig::fromJson(
        Json{{"vq", {{"codebook_size", 32}, {"face_codes", 4}}}, {"predictor", {{"no_vq", true}}}},
        "n.json");
    ASSERT_FALSE(novq.ok());
    EXPECT_NE(novq.error().message.find("n.json.vq.face_codes"), std::string::npos);
}

// Factored codes' face guidance (sampling.face_guidance_scale s: the face guided at 1 + s (g - 1)):
// at s = 0 a window guided at g = 2 draws its head from the guided head marginal and its face
// from the unguided (g = 1) face marginal, the same weights and past throughout.
TEST(Generator, FactoredCodesGuideTheFaceAtItsOwnScale) {
    const Clip c = clip(64, 4);
    const int heads = 8, faces = 4;
    auto marginals = [&](double guidance, double faceScale) {
        ModelConfig config = ModelConfig::studio();
        config.vq.layers = 1;
        config.vq.codebookSize = heads * faces;
        config.vq.faceCodes = faces;
        config.predictor.speakerDropout = 0.2;  // a null speaker, so the guided path runs
        config.sampling.guidance = guidance;
        config.faceGuidanceScale = faceScale;
        EXPECT_TRUE(config.validate("c").ok());
        const auto bundle = ModelBundle::create(config, 11);  // the same weights for all
        auto g = Generator::create(bundle, c.mel, &c.speaker, 3);
        EXPECT_TRUE(g.ok());
        EXPECT_TRUE(g->generate().ok());
        const std::vector<float> p = g->distribution(0);
        std::vector<double> h(heads, 0.0), f(faces, 0.0);
        for (int i = 0; i < heads; ++i)
            for (int j = 0; j < faces; ++j) {
                h[size_t(i)] += p[size_t(i * faces + j)];
                f[size_t(j)] += p[size_t(i * faces + j)];
            }
        return std::make_pair(h, f);
    };
    const auto unguided = marginals(1.0, 1.0), guided = marginals(2.0, 1.0),
               faceUnguided = marginals(2.0, 0.0);
    double headMoved = 0, faceMoved = 0;
    for (int i = 0; i < heads; ++i) {
        EXPECT_NEAR(faceUnguided.first[size_t(i)], guided.first[size_t(i)], 1e-5);
        headMoved =
            std::max(headMoved, std::abs(guided.first[size_t(i)] - unguided.first[size_t(i)]));
    }
    for (int j = 0; j < faces; ++j) {
        EXPECT_NEAR(faceUnguided.second[size_t(j)], unguided.second[size_t(j)], 1e-5);
        faceMoved =
            std::max(faceMoved, std::abs(guided.second[size_t(j)] - unguided.second[size_t(j)]));
    }
    EXPECT_GT(headMoved, 1e-4) << "guidance moves the head marginal";
    EXPECT_GT(faceMoved, 1e-4) << "and, at scale 1, the face marginal";

    ModelConfig one = ModelConfig::studio();
    EXPECT_DOUBLE_EQ(one.faceGuidance(3.0), 3.0);
    one.faceGuidanceScale = 0.5;
    EXPECT_DOUBLE_EQ(one.faceGuidance(3.0), 2.0);
    const auto bad =
        ModelConfig::fromJson(Json{{"sampling", {{"face_guidance_scale", 5.0}}}}, "g.json");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("g.json.sampling.face_guidance_scale"), std::string::npos);
    // A model with one codebook refuses face sampling and keeps its config.
    const auto single = ModelBundle::create(ModelConfig::studio(), 11);
    const Status s = single->setFaceSampling(-1, 0.5, "one.lsm");
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("one.lsm"), std::string::npos);
    EXPECT_NE(s.error().message.find("one codebook"), std::string::npos);
    EXPECT_DOUBLE_EQ(single->config().faceGuidanceScale, 1.0);
    EXPECT_TRUE(single->setFaceSampling(-1, -1, "one.lsm").ok())
        << "nothing asked, nothing refused";
}

// Factored codes: an unsteered window's distribution comes from the predictor's head and face
// part logits, a steered one from the K summed logits (steering's bias is not a sum of parts).
// With all-zero steering scores the bias is zero, so both paths must give the same distribution
// and the same track, with a face temperature and a face guidance of its own.
TEST(Generator, FactoredPartsGiveTheDistributionOfTheSummedLogits) {
    const Clip c = clip(64, 4);
    const int heads = 8, faces = 4;
    ModelConfig config = ModelConfig::studio();
    config.vq.layers = 1;
    config.vq.codebookSize = heads * faces;
    config.vq.faceCodes = faces;
    config.predictor.speakerDropout = 0.2;
    config.sampling.guidance = 2.0;
    config.faceTemperatureScale = 1.5;
    config.faceGuidanceScale = 0.5;
    ASSERT_TRUE(config.validate("c").ok());
    const auto bundle = ModelBundle::create(config, 11);
    auto g = Generator::create(bundle, c.mel, &c.speaker, 3);
    ASSERT_TRUE(g.ok()) << g.error().message;
    ASSERT_TRUE(g->generate().ok());
    const int windows = g->windowCount();
    std::vector<std::vector<float>> parts;
    for (int k = 0; k < windows; ++k)
        parts.push_back(g->distribution(k));
    const std::vector<int> track = codes(*g);

    ASSERT_TRUE(g->setSteeringScores(SteeringScores(size_t(heads * faces), {0, 0, 0, 0})).ok());
    SamplingParams steered = g->sampling(0);
    steered.steer[size_t(Intent::Smile)] = 1.0;
    ASSERT_TRUE(steered.steered());
    g->setSampling(0, windows, steered);
    EXPECT_EQ(codes(*g), track) << "the same draws";
    double moved = 0;
    for (int k = 0; k < windows; ++k) {
        const std::vector<float> summed = g->distribution(k);
        ASSERT_EQ(summed.size(), parts[size_t(k)].size());
        for (size_t i = 0; i < summed.size(); ++i) {
            EXPECT_NEAR(summed[i], parts[size_t(k)][i], 1e-5) << "window " << k << " code " << i;
            moved = std::max(moved, double(std::abs(summed[i] - 1.0f / float(summed.size()))));
        }
    }
    EXPECT_GT(moved, 1e-3) << "not a uniform distribution";
}

TEST(Generator, GuidanceNeedsAPredictorTrainedWithTheNullSpeaker) {
    ModelConfig cfg = ModelConfig::studio();
    EXPECT_TRUE(cfg.checkGuidance(1.0, "m.lsm").ok());
    const Status s = cfg.checkGuidance(2.0, "m.lsm");
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("m.lsm"), std::string::npos);
    EXPECT_NE(s.error().message.find("speaker_dropout"), std::string::npos);
    cfg.predictor.speakerDropout = 0.1;
    EXPECT_TRUE(cfg.checkGuidance(2.0, "m.lsm").ok());
    // The config file says the same at load time.
    const auto bad = ModelConfig::fromJson(Json{{"sampling", {{"guidance", 2.0}}}}, "g.json");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("g.json.sampling.guidance"), std::string::npos);
    const auto good = ModelConfig::fromJson(
        Json{{"predictor", {{"speaker_dropout", 0.2}}}, {"sampling", {{"guidance", 2.0}}}},
        "g.json");
    ASSERT_TRUE(good.ok()) << good.error().message;
    EXPECT_EQ(good->sampling.guidance, 2.0);
    EXPECT_EQ(good->predictor.speakerDropout, 0.2);
    EXPECT_FALSE(
        ModelConfig::fromJson(Json{{"predictor", {{"speaker_dropout", 1.0}}}}, "g.json").ok());
}

// A long clip opened with a head: the first windows are usable at once, the rest comes from a
// tail run elsewhere, and the result is the clip generated in one go, bit for bit.
TEST(Generator, AHeadAndItsTailGiveTheWholeClipBitForBit) {
    const Clip c = clip(2600, 4);  // 325 windows: three encoder batches
    Generator whole = make(c, 5);
    auto g = Generator::create(testModel(), c.mel, &c.speaker, 5, nullProgress(), 1);
    ASSERT_TRUE(g.ok()) << g.error().message;
    EXPECT_EQ(g->readyWindows(), 128);  // the head rounds up to one encoder batch
    ASSERT_TRUE(g->generate().ok());
    const std::vector<int> all = codes(whole);
    std::vector<int> got = codes(*g);
    EXPECT_TRUE(std::equal(all.begin(), all.begin() + 128, got.begin()));
    EXPECT_TRUE(std::all_of(got.begin() + 128, got.end(), [](int code) { return code == -1; }));
    // Beyond the head: the rest pose, and nothing to edit yet.
    EXPECT_EQ(g->motion().frames(), 2600);
    const MotionMatrix rest = g->motion().data().bottomRows(1000);
    EXPECT_TRUE((rest.rowwise() - rest.row(0)).isZero(0)) << "the tail's frames are not at rest";
    EXPECT_TRUE(g->distribution(200).empty());
    EXPECT_TRUE(g->takes(200, 3).empty());
    EXPECT_TRUE(g->resample(200).empty());
    EXPECT_TRUE(g->setToken(200, 3).empty());

    {  // A tail given back without running leaves everything pending.
        std::unique_ptr<GeneratorTail> unused = g->takeTail();
        ASSERT_NE(unused, nullptr);
        EXPECT_TRUE(g->finishTail(std::move(*unused)).empty());
        EXPECT_EQ(g->readyWindows(), 128);
    }
    std::unique_ptr<GeneratorTail> tail = g->takeTail();
    ASSERT_NE(tail, nullptr);
    EXPECT_EQ(tail->firstWindow(), 128);
    // Cancelled after its first batch: what it did is installed, the rest stays pending.
    test::CancelAfter cancel(1);
    EXPECT_EQ(tail->run(cancel).error().code, ErrorCode::Cancelled);
    std::vector<int> changed = g->finishTail(std::move(*tail));
    EXPECT_EQ(g->readyWindows(), 256);
    EXPECT_EQ(changed.size(), 128u);
    tail = g->takeTail();
    ASSERT_NE(tail, nullptr);
    EXPECT_EQ(tail->firstWindow(), 256);
    ASSERT_TRUE(tail->run().ok());
    changed = g->finishTail(std::move(*tail));
    EXPECT_EQ(changed.size(), size_t(325 - 256));
    EXPECT_EQ(g->readyWindows(), g->windowCount());
    EXPECT_EQ(g->takeTail(), nullptr);
    EXPECT_EQ(codes(*g), all);
    EXPECT_TRUE(g->motion().data() == whole.motion().data());
    EXPECT_EQ(g->distribution(300), whole.distribution(300));
    // And it edits as the whole clip does.
    EXPECT_EQ(g->resample(250), whole.resample(250));
    EXPECT_EQ(codes(*g), codes(whole));
    EXPECT_TRUE(g->motion().data() == whole.motion().data());
}

TEST(Generator, ATailWhoseContextWasEditedMeanwhileIsDerivedAgain) {
    const Clip c = clip(1400, 6);  // 175 windows
    Generator whole = make(c, 9);
    auto g = Generator::create(testModel(), c.mel, &c.speaker, 9, nullProgress(), 100);
    ASSERT_TRUE(g.ok());
    ASSERT_TRUE(g->generate().ok());
    std::unique_ptr<GeneratorTail> tail = g->takeTail();
    ASSERT_NE(tail, nullptr);
    // An edit at the head's end while the tail runs: the tail saw the old context.
    const int code = (whole.tokens()[127].code + 1) % testModel()->config().vq.codebookSize;
    g->setToken(127, code);
    whole.setToken(127, code);
    ASSERT_TRUE(tail->run().ok());
    g->finishTail(std::move(*tail));
    EXPECT_EQ(codes(*g), codes(whole));
    EXPECT_TRUE(g->motion().data() == whole.motion().data());
}
