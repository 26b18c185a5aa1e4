#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/face/proxyhead.h"
#include "core/inspect/clipdistribution.h"
#include "core/inspect/codemap.h"
#include "core/inspect/codesummary.h"
#include "core/inspect/codeusage.h"
#include "core/inspect/inspectreport.h"
#include "core/inspect/speakercontext.h"
#include "core/inspect/vqroundtrip.h"
#include "core/model/codebook.h"
#include "core/model/generator.h"
#include "core/model/modelbundle.h"
#include "core/model/trainer.h"
#include "core/motion/l2ldataset.h"
#include "core/plot/canvas.h"
#include "tests/model/tinyconfig.h"
#include "tests/testutil.h"

using namespace ls;

namespace {

ModelConfig tinyConfig() {
    return test::tinyModelConfig(24, 12, 12, 1000);
}

// Structured listener motion (sines of different speeds per sequence) and speaker motion/audio.
L2LSplit tinySplit(int count) {
    L2LSplit s;
    s.count = count;
    s.listener.resize(size_t(s.count) * 64 * 56);
    s.speaker.resize(s.listener.size());
    s.audio.resize(size_t(s.count) * 256 * 128);
    for (int i = 0; i < s.count; ++i)
        for (int t = 0; t < 64; ++t)
            for (int c = 0; c < 56; ++c) {
                const size_t at = (size_t(i) * 64 + size_t(t)) * 56 + size_t(c);
                const double scale = c >= 50 ? 0.1 : 1.0;
                s.listener[at] = float(scale * std::sin(0.05 * (1 + i % 4) * t + 0.5 * i + c));
                s.speaker[at] = float(scale * std::cos(0.1 * t + i + 0.3 * c));
            }
    for (size_t a = 0; a < s.audio.size(); ++a)
        s.audio[a] = float((a * 2654435761u) % 1000) / 100.0f;
    return s;
}

// Trained once and kept under LS_TEST_TMP (each ctest entry runs the binary anew): a few
// seconds of training on an idle machine.
struct Tiny {
    L2LSplit split;
    std::shared_ptr<ModelBundle> bundle;
};

const Tiny& tiny() {
    static const Tiny t = [] {
        Tiny x;
        x.split = tinySplit(16);
        const char* root = std::getenv("LS_TEST_TMP");
        const std::filesystem::path dir =
            std::filesystem::path(root ? root : std::filesystem::temp_directory_path().string()) /
            "inspect-tiny-v1";
        const std::string model = (dir / "tiny.lsm").string();
        if (auto cached = ModelBundle::load(model); cached.ok()) {
            x.bundle = *cached;
            return x;
        }
        const std::string data = test::processScratchDir("inspect-data");
        EXPECT_TRUE(writeL2LSplit(data, "train", x.split).ok());
        std::filesystem::create_directories(dir);
        TrainOptions o;
        o.dataDir = data;
        o.config = tinyConfig();
        o.outPath = model;
        o.quiet = true;
        auto trained = trainModel(o, nullProgress(), nullptr);
        EXPECT_TRUE(trained.ok()) << (trained.ok() ? "" : trained.error().message);
        auto loaded = ModelBundle::load(o.outPath);
        EXPECT_TRUE(loaded.ok());
        x.bundle = *loaded;
        return x;
    }();
    return t;
}

MotionSequence still(int frames) {
    return MotionSequence(MotionMatrix::Zero(frames, kMotionDims), kDefaultFps);
}

}  // namespace

TEST(Codebook, VectorsDecodeAndEncode) {
    const ModelBundle& b = *tiny().bundle;
    const Eigen::MatrixXf v = codebookVectors(b);
    EXPECT_EQ(v.rows(), 32);
    EXPECT_EQ(v.cols(), 32);
    auto m = decodeTokens(b, {3, 3, 3, 3});
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(m->frames(), 32);
    auto codes = encodeMotion(b, *m);
    ASSERT_TRUE(codes.ok());
    EXPECT_EQ(codes->size(), 4u);
    // Errors, not crashes.
    EXPECT_EQ(decodeTokens(b, {32}).error().code, ErrorCode::InvalidArgument);
    EXPECT_EQ(decodeTokens(b, {}).error().code, ErrorCode::InvalidArgument);
    EXPECT_EQ(decodeTokenBatch(b, {{1, 2}, {1}}).error().code, ErrorCode::InvalidArgument);
    EXPECT_EQ(encodeMotion(b, still(20)).error().code, ErrorCode::Shape);
}

// The inspector's predictions follow the Generator's rule for factored codes: with the face
// at scale 0 of a guidance of 2, every row's head marginal is the guided one and its face
// marginal the unguided one (the same untrained weights throughout).
TEST(Inspect, PredictionsGuideTheFaceAtItsOwnScale) {
    const int heads = 8, faces = 4;
    const L2LSplit split = tinySplit(2);
    std::vector<std::vector<int>> tokens(2);
    for (int i = 0; i < 2; ++i)
        for (int w = 0; w < 8; ++w)
            tokens[size_t(i)].push_back((5 * w + 3 * i) % (heads * faces));
    auto marginals = [&](double guidance, double faceScale) {
        ModelConfig c = tinyConfig();
        c.vq.codebookSize = heads * faces;
        c.vq.faceCodes = faces;
        c.predictor.speakerDropout = 0.2;
        c.sampling.guidance = guidance;
        c.faceGuidanceScale = faceScale;
        EXPECT_TRUE(c.validate("c").ok());
        auto d = predictSplit(*ModelBundle::create(c, 11), split, tokens, 0.7);
        EXPECT_TRUE(d.ok());
        Eigen::MatrixXd h = Eigen::MatrixXd::Zero(d->probability.rows(), heads);
        Eigen::MatrixXd f = Eigen::MatrixXd::Zero(d->probability.rows(), faces);
        for (Eigen::Index r = 0; r < d->probability.rows(); ++r)
            for (int i = 0; i < heads; ++i)
                for (int j = 0; j < faces; ++j) {
                    h(r, i) += d->probability(r, i * faces + j);
                    f(r, j) += d->probability(r, i * faces + j);
                }
        return std::make_pair(h, f);
    };
    const auto unguided = marginals(1.0, 1.0), guided = marginals(2.0, 1.0),
               faceUnguided = marginals(2.0, 0.0);
    ASSERT_EQ(guided.first.rows(), 2 * (8 - 4));
    EXPECT_LT((faceUnguided.first - guided.first).cwiseAbs().maxCoeff(), 1e-5);
    EXPECT_LT((faceUnguided.second - unguided.second).cwiseAbs().maxCoeff(), 1e-5);
    EXPECT_GT((guided.second - unguided.second).cwiseAbs().maxCoeff(), 1e-4)
        << "at scale 1 guidance moves the face marginal";
}

TEST(Inspect, UsageCountsSumToTheWindows) {
    const Tiny& t = tiny();
    auto tokens = encodeListenerSplit(*t.bundle, t.split);
    ASSERT_TRUE(tokens.ok());
    ASSERT_EQ(tokens->size(), 16u);
    auto d = predictSplit(*t.bundle, t.split, *tokens, 0.7);
    ASSERT_TRUE(d.ok()) << d.error().message;
    // 8 windows per 64-frame sequence; the predictor sees windows pastTokens..7.
    EXPECT_EQ(d->probability.rows(), 16 * (8 - 4));
    for (Eigen::Index r = 0; r < d->probability.rows(); ++r)
        EXPECT_NEAR(d->probability.row(r).sum(), 1.0, 1e-4);
    const CodeUsage u = computeUsage(32, *tokens, *d, 0.9, 7);
    int64_t encoded = 0, predicted = 0;
    for (int c = 0; c < 32; ++c) {
        encoded += u.encoded[size_t(c)];
        predicted += u.predicted[size_t(c)];
    }
    EXPECT_EQ(encoded, 16 * 8);
    EXPECT_EQ(encoded, u.encodedWindows);
    EXPECT_EQ(predicted, 16 * 4);
    EXPECT_EQ(predicted, u.predictedWindows);
    EXPECT_GE(u.encodedPerplexity, 1.0);
    EXPECT_LE(u.encodedPerplexity, 32.0 + 1e-9);
    for (int c : u.dead)
        EXPECT_EQ(u.encoded[size_t(c)], 0);
    EXPECT_EQ(computeUsage(32, *tokens, *d, 0.9, 7).predicted, u.predicted);  // seeded
    // Wrong token rows fail with a message.
    EXPECT_FALSE(predictSplit(*t.bundle, t.split, {}, 1.0).ok());
}

TEST(Inspect, Perplexity) {
    EXPECT_NEAR(perplexity({5, 5, 5, 5}), 4.0, 1e-9);
    EXPECT_NEAR(perplexity({7, 0, 0, 0}), 1.0, 1e-9);
    EXPECT_EQ(perplexity({0, 0}), 0.0);
}

TEST(Inspect, DecodeReencodeRate) {
    ProxyHead face;
    std::vector<MotionSequence> snippets;
    auto s = summariseCodes(*tiny().bundle, face, &snippets);
    ASSERT_TRUE(s.ok()) << s.error().message;
    ASSERT_EQ(s->size(), 32u);
    ASSERT_EQ(snippets.size(), 32u);
    EXPECT_EQ(snippets[5].frames(), 32);
    const double rate = roundTripRate(*s);
    std::printf("tiny bundle: decode/re-encode returns the code for %.1f%% of the codes\n",
                100 * rate);
    EXPECT_GE(rate, 0.0);
    EXPECT_LE(rate, 1.0);
    for (const CodeSummary& c : *s) {
        EXPECT_FALSE(c.label.empty());
        EXPECT_EQ(c.dominant.size(), 3u);
    }

    // The shipped studio model, where realism matters: most codes come back.
    const std::string studio = std::string(LS_SOURCE_DIR) + "/models/studio.lsm";
    if (!std::filesystem::exists(studio))
        GTEST_SKIP() << "no " << studio;
    auto bundle = ModelBundle::load(studio);
    ASSERT_TRUE(bundle.ok());
    auto ss = summariseCodes(**bundle, face);
    ASSERT_TRUE(ss.ok());
    const double studioRate = roundTripRate(*ss);
    std::printf("models/studio.lsm: decode/re-encode returns the code for %.1f%% of %zu codes\n",
                100 * studioRate, ss->size());
    EXPECT_GT(studioRate, 0.5);
}

TEST(Inspect, MapIsDeterministic) {
    const Eigen::MatrixXf v = codebookVectors(*tiny().bundle);
    const CodeMap a = computeCodeMap(v, 4), b = computeCodeMap(v, 4);
    EXPECT_TRUE(a.coordinates.isApprox(b.coordinates));
    EXPECT_EQ(a.coordinates, b.coordinates);
    EXPECT_EQ(a.neighbours, b.neighbours);
    EXPECT_GE(a.explained[0], a.explained[1]);
    for (size_t c = 0; c < a.neighbours.size(); ++c) {
        ASSERT_EQ(a.neighbours[c].size(), 4u);
        for (int n : a.neighbours[c])
            EXPECT_NE(n, int(c));
        for (size_t i = 1; i < 4; ++i)
            EXPECT_LE(a.neighbourDistance[c][i - 1], a.neighbourDistance[c][i]);
    }
    // Points on a line: one axis explains everything; the sign convention holds.
    Eigen::MatrixXf line(5, 3);
    for (int i = 0; i < 5; ++i)
        line.row(i) << float(i), float(-2 * i), 1.0f;
    const CodeMap l = computeCodeMap(line, 1);
    EXPECT_NEAR(l.explained[0], 1.0, 1e-6);
    // The axis is +-(1, -2, 0) / sqrt(5); its largest entry is made positive: (-1, 2, 0).
    EXPECT_GT(l.coordinates(0, 0), l.coordinates(4, 0));
    EXPECT_EQ(l.neighbours[0], std::vector<int>{1});
}

TEST(Inspect, LabelsFollowTheDocumentedThresholds) {
    ProxyHead face;
    auto s = summariseSnippet(still(32), face);
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(s->label, "still");
    EXPECT_NEAR(s->lipMean, 0.0, 1e-9);

    MotionSequence nod = still(32);
    for (int t = 0; t < 32; ++t)
        nod.data()(t, kRotationOffset) = float(0.08 * std::sin(2 * M_PI * t / 32.0));
    s = summariseSnippet(nod, face);
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(s->label, "nod");
    EXPECT_NEAR(s->pitchRange, 0.16, 0.01);

    MotionSequence smile = still(32);
    for (int t = 0; t < 32; ++t)
        smile.data()(t, 1) = float(1.5 * t / 31.0);  // component 1: smile
    s = summariseSnippet(smile, face);
    ASSERT_TRUE(s.ok());
    EXPECT_GT(s->lipDelta, 0.0);
    EXPECT_EQ(s->label, "smile onset");
    EXPECT_EQ(s->dominant[0], 1);

    MotionSequence open = still(32);
    for (int t = 0; t < 32; ++t)
        open.data()(t, kJawOffset) = 0.15f;
    s = summariseSnippet(open, face);
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(s->label.rfind("mouth open"), 0u) << s->label;

    CodeSummary both;
    both.pitchRange = 0.1;
    both.pitchSpeed = 1.0;
    both.lipDelta = 0.05;
    EXPECT_EQ(codeLabel(both), "nod + smile onset");
    CodeSummary hold;
    hold.jawRange = 0.03;
    EXPECT_EQ(codeLabel(hold), "hold");
}

TEST(Inspect, TopContextsAreSortedAndSummarised) {
    const Tiny& t = tiny();
    auto tokens = encodeListenerSplit(*t.bundle, t.split);
    ASSERT_TRUE(tokens.ok());
    auto d = predictSplit(*t.bundle, t.split, *tokens, 1.0);
    ASSERT_TRUE(d.ok());
    const EnergyTable e = computeEnergies(t.split, *d);
    ASSERT_EQ(e.energy.size(), size_t(d->probability.rows()));
    const auto top = topContexts(2, 5, t.split, *d, *tokens, e);
    ASSERT_EQ(top.size(), 5u);
    for (size_t i = 1; i < top.size(); ++i)
        EXPECT_GE(top[i - 1].probability, top[i].probability);
    Eigen::Index best = 0;
    d->probability.col(2).maxCoeff(&best);
    EXPECT_FLOAT_EQ(top[0].probability, d->probability(best, 2));
    EXPECT_EQ(top[0].groundTruth, (*tokens)[size_t(top[0].sequence)][size_t(top[0].window)]);
    EXPECT_GT(top[0].speakerPitchRange + top[0].speakerJawRange, 0.0);
    EXPECT_TRUE(topContexts(99, 5, t.split, *d, *tokens, e).empty());
}

TEST(Inspect, ClipDistributionMatrix) {
    const Tiny& t = tiny();
    const int frames = 80;
    Eigen::MatrixXf mel = Eigen::MatrixXf::Random(4 * frames, 128);
    const MotionSequence speaker = t.split.speakerSequence(0).slice(0, 64);
    MotionSequence longer(MotionMatrix::Zero(frames, kMotionDims), kDefaultFps);
    longer.data().topRows(64) = speaker.data();
    auto g = Generator::create(t.bundle, mel, &longer, 3);
    ASSERT_TRUE(g.ok()) << g.error().message;
    ASSERT_TRUE(g->generate().ok());
    const Eigen::MatrixXf m = clipDistributionMatrix(*g);
    ASSERT_EQ(m.rows(), 10);
    ASSERT_EQ(m.cols(), 32);
    for (int w = 0; w < 10; ++w)
        EXPECT_NEAR(m.row(w).sum(), 1.0, 1e-4);
    const std::vector<int> top = topCodes(m, 3);
    ASSERT_EQ(top.size(), 3u);
    EXPECT_GE(m.col(top[0]).sum(), m.col(top[1]).sum());
}

TEST(Inspect, ReportIsWrittenWithAllItsParts) {
    const Tiny& t = tiny();
    ProxyHead face;
    auto atlas = buildAtlas(*t.bundle, face, &t.split);
    ASSERT_TRUE(atlas.ok()) << atlas.error().message;
    atlas->dataSplit = "tiny/train";
    ASSERT_TRUE(atlas->hasUsage);
    EXPECT_EQ(atlas->contexts.size(), 32u);
    // Stand-in thumbnails (rendering needs a display; the CLI test renders real ones).
    std::vector<RgbaImage> thumbs;
    for (int c = 0; c < 32; ++c)
        thumbs.push_back(PlotCanvas(24, 24, PlotCanvas::codeColour(c)).image());
    const std::string out = test::scratchDir("inspect-report");
    auto files = writeInspectReport(*atlas, thumbs, out);
    ASSERT_TRUE(files.ok()) << files.error().message;
    for (const char* name :
         {"report.md", "usage.png", "map.png", "contact-sheet.png", "atlas.json"})
        EXPECT_TRUE(std::filesystem::exists(out + "/" + name)) << name;
    std::ifstream in(out + "/report.md");
    std::stringstream md;
    md << in.rdbuf();
    for (const char* part :
         {"# Codebook report", "## Usage", "![usage](usage.png)", "## VQ round trip", "| rot x |",
          "## Map", "![map](map.png)", "## Contact sheet", "## Codes", "| 31 |",
          "## Speaker contexts", "perplexity"})
        EXPECT_NE(md.str().find(part), std::string::npos) << part;
    // Without data: still a report, saying so.
    auto bare = buildAtlas(*t.bundle, face, nullptr);
    ASSERT_TRUE(bare.ok());
    EXPECT_FALSE(bare->hasUsage);
    ASSERT_TRUE(writeInspectReport(*bare, {}, out + "/bare").ok());
    EXPECT_TRUE(std::filesystem::exists(out + "/bare/report.md"));
    EXPECT_FALSE(std::filesystem::exists(out + "/bare/contact-sheet.png"));
    // An unwritable folder is an error naming it.
    auto bad = writeInspectReport(*bare, {}, "/proc/nope/inspect");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("/proc/nope"), std::string::npos);
}

// The VQ round trip against statistics computed here from the split and the decoded tokens.
TEST(Inspect, VqRoundTripComparesEveryChannel) {
    const Tiny& t = tiny();
    auto tokens = encodeListenerSplit(*t.bundle, t.split);
    ASSERT_TRUE(tokens.ok());
    auto r = vqRoundTrip(*t.bundle, t.split, *tokens);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->sequences, 16);
    EXPECT_EQ(r->framesPerSequence, int((*tokens)[0].size()) * 8);
    ASSERT_EQ(r->channels.size(), size_t(kMotionDims));
    auto decoded = decodeTokenBatch(*t.bundle, *tokens);
    ASSERT_TRUE(decoded.ok());
    for (const int c : {0, 17, 50, 55}) {
        double sumIn = 0, sumIn2 = 0, sumOut = 0, sumOut2 = 0, sumInOut = 0, absErr = 0;
        const double n = 16.0 * r->framesPerSequence;
        for (int i = 0; i < 16; ++i)
            for (int f = 0; f < r->framesPerSequence; ++f) {
                const double a = t.split.listener[(size_t(i) * 64 + size_t(f)) * 56 + size_t(c)];
                const double b = (*decoded)[size_t(i)].data()(f, c);
                sumIn += a, sumIn2 += a * a, sumOut += b, sumOut2 += b * b, sumInOut += a * b;
                absErr += std::abs(a - b);
            }
        const double varIn = sumIn2 / n - std::pow(sumIn / n, 2);
        const double varOut = sumOut2 / n - std::pow(sumOut / n, 2);
        const double cov = sumInOut / n - sumIn / n * sumOut / n;
        const ChannelRoundTrip& ch = r->channels[size_t(c)];
        EXPECT_EQ(ch.channel, c);
        EXPECT_NEAR(ch.inputStd, std::sqrt(varIn), 1e-6);
        EXPECT_NEAR(ch.decodedStd, std::sqrt(std::max(0.0, varOut)), 1e-5);
        EXPECT_NEAR(ch.correlation, cov / std::sqrt(varIn * varOut), 1e-4);
        EXPECT_NEAR(ch.meanAbsError, absErr / n, 1e-6);
    }
    EXPECT_EQ(motionChannelName(1), "exp 1");
    EXPECT_EQ(motionChannelName(50), "rot x");
    EXPECT_EQ(motionChannelName(55), "jaw z");
    // Tokens of another split are refused, naming the mismatch.
    std::vector<std::vector<int>> fewer(tokens->begin(), tokens->begin() + 3);
    auto bad = vqRoundTrip(*t.bundle, t.split, fewer);
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, ErrorCode::InvalidArgument);
    EXPECT_NE(bad.error().message.find("3 token rows"), std::string::npos);
}
