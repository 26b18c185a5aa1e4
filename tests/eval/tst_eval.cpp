#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/base/fileio.h"
#include "core/eval/baselines.h"
#include "core/eval/evalreport.h"
#include "core/eval/evaluator.h"
#include "core/eval/modelmethod.h"
#include "core/eval/plantedpolicy.h"
#include "core/model/modelbundle.h"
#include "core/synth/corpus.h"
#include "core/synth/synthconfig.h"
#include "tests/testutil.h"

namespace ls {
namespace {

// A small synthetic corpus (written once per test process) and its splits.
struct Corpus {
    std::shared_ptr<const L2LSplit> train, test;
    std::string dir;
};

const Corpus& corpus() {
    static const Corpus c = [] {
        const std::string dir = test::processScratchDir("eval-corpus");
        SynthConfig config;
        config.trainConversations = 3;
        config.testConversations = 1;
        config.conversationSeconds = 24;
        EXPECT_TRUE(writeCorpus(config, 5, dir).ok());
        auto train = readL2LSplit(dir, "train");
        auto test = readL2LSplit(dir, "test");
        EXPECT_TRUE(train.ok() && test.ok());
        return Corpus{std::make_shared<L2LSplit>(std::move(*train)),
                      std::make_shared<L2LSplit>(std::move(*test)), dir};
    }();
    return c;
}

EvalOptions quickOptions() {
    EvalOptions o;
    o.bootstrap = 30;
    o.samples = 2;
    o.kmeansFrames = 3000;
    return o;
}

Evaluator& evaluator() {
    static Evaluator e = [] {
        auto r = Evaluator::create(corpus().train, corpus().test, quickOptions());
        EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
        return std::move(*r);
    }();
    return e;
}

// Returns the ground-truth listener: every distance to the ground truth must vanish.
class Oracle final : public ListenerMethod {
public:
    std::string name() const override { return "Oracle"; }
    Result<MotionSequence> predict(const EvalInput& input, int) override {
        return corpus().test->listenerSequence(input.index);
    }
};

double value(const MethodScores& m, const std::string& key) {
    const auto it = m.metrics.find(key);
    return it == m.metrics.end() ? std::nan("") : it->second.value;
}

Result<MethodScores> run(const std::string& baseline,
                         std::shared_ptr<const ModelBundle> model = {}) {
    BaselineContext ctx;
    ctx.train = corpus().train;
    ctx.delayFrames = evaluator().trainingLag();
    ctx.model = std::move(model);
    LS_ASSIGN_OR_RETURN(auto method, makeBaseline(baseline, ctx));
    return evaluator().evaluate(*method);
}

TEST(Evaluator, OracleHasZeroDistanceAndGroundTruthStatistics) {
    ASSERT_GT(evaluator().testCount(), 10);
    Oracle oracle;
    auto s = evaluator().evaluate(oracle);
    ASSERT_TRUE(s.ok()) << s.error().message;
    const MethodScores& gt = evaluator().groundTruth();
    for (const char* block : {"expression", "rotation"}) {
        const std::string b = block;
        EXPECT_EQ(value(*s, b + ".l2"), 0.0);
        EXPECT_NEAR(value(*s, b + ".fd"), 0.0, 1e-8);
        EXPECT_NEAR(value(*s, b + ".pfd"), 0.0, 1e-8);
        EXPECT_NEAR(value(*s, b + ".rpcc"), 0.0, 1e-12);
        for (const char* m : {".variation", ".si", ".pcc", ".tlcc_peak"})
            EXPECT_NEAR(value(*s, b + m), value(gt, b + m), 1e-12) << b << m;
        const Estimate& e = s->metrics.at(b + ".fd");
        EXPECT_LE(e.low, e.high);
    }
    // GT statistics are sane: several clusters used, a synchrony signal that varies.
    EXPECT_GT(value(gt, "expression.si"), 0.5);
    EXPECT_LE(value(gt, "expression.si"), std::log(15.0) + 1e-9);
    EXPECT_LE(value(gt, "rotation.si"), std::log(9.0) + 1e-9);
    EXPECT_GE(evaluator().trainingLag(), 0);
    EXPECT_EQ(gt.tlccExpression.size(), 61u);
}

TEST(PlantedPolicy, RedrawsTheListenerOfEachWindowsConversation) {
    auto config = loadSynthConfig(corpus().dir + "/synth_config.json");
    ASSERT_TRUE(config.ok()) << config.error().message;
    const L2LSplit& test = *corpus().test;
    auto method = makePlantedPolicyMethod(test, corpus().dir, *config, 3);
    ASSERT_TRUE(method.ok()) << method.error().message;
    EXPECT_EQ((*method)->name(), "Planted policy");
    EXPECT_TRUE((*method)->stochastic());
    // Consecutive windows are cut from one take of the conversation (windows every 32 frames).
    ASSERT_GE(test.count, 2);
    ASSERT_EQ(std::stoi(test.files[size_t(test.frames) * 3 + 2]) - std::stoi(test.files[2]), 32);
    auto a = (*method)->predict({0, nullptr, nullptr}, 0);
    auto b = (*method)->predict({1, nullptr, nullptr}, 0);
    auto c = (*method)->predict({0, nullptr, nullptr}, 1);
    ASSERT_TRUE(a.ok() && b.ok() && c.ok());
    EXPECT_EQ(a->frames(), test.frames);
    EXPECT_TRUE(a->data().bottomRows(32) == b->data().topRows(32));
    EXPECT_FALSE(a->data() == c->data());
    EXPECT_FALSE(a->data() == test.listenerSequence(0).data());
    // Another take of the same policy: the ground truth's amount of motion.
    auto s = evaluator().evaluate(**method);
    ASSERT_TRUE(s.ok()) << s.error().message;
    const MethodScores& gt = evaluator().groundTruth();
    for (const char* block : {"expression.variation", "rotation.variation"}) {
        EXPECT_GT(value(*s, block), 0.5 * value(gt, block)) << block;
        EXPECT_LT(value(*s, block), 2.0 * value(gt, block)) << block;
    }

    L2LSplit anonymous = test;
    anonymous.files.clear();
    auto noFiles = makePlantedPolicyMethod(anonymous, corpus().dir, *config, 3);
    ASSERT_FALSE(noFiles.ok());
    EXPECT_NE(noFiles.error().message.find("files strings"), std::string::npos);
    auto elsewhere = makePlantedPolicyMethod(test, corpus().dir + "/missing", *config, 3);
    ASSERT_FALSE(elsewhere.ok());
    EXPECT_NE(elsewhere.error().message.find("missing/conversations/test/conv_000/events.json"),
              std::string::npos)
        << elsewhere.error().message;
}

TEST(Baselines, MedianIsStillAndMirrorIsSynchronous) {
    auto median = run("median");
    ASSERT_TRUE(median.ok()) << median.error().message;
    EXPECT_EQ(value(*median, "expression.variation"), 0.0);
    EXPECT_EQ(value(*median, "expression.si"), 0.0);
    EXPECT_TRUE(std::isnan(value(*median, "expression.pcc")));  // constant: undefined
    auto mirror = run("mirror");
    ASSERT_TRUE(mirror.ok()) << mirror.error().message;
    // Smoothing (5 frames) takes the edge off syllable-rate lip motion: high, not 1.
    EXPECT_GT(value(*mirror, "expression.pcc"), 0.7);
    EXPECT_GT(value(*mirror, "rotation.pcc"), 0.9);
    EXPECT_EQ(value(*mirror, "expression.tlcc_peak"), 0.0);
    auto delayed = run("delayed_mirror");
    ASSERT_TRUE(delayed.ok());
    if (evaluator().trainingLag() > 3) {
        EXPECT_NEAR(value(*delayed, "expression.tlcc_peak"), evaluator().trainingLag(), 2.0);
    }
}

TEST(Baselines, RandomFacesAreLessRealisticThanRealSequences) {
    auto random = run("random");
    auto noise = run("random_expression");
    auto nn = run("nn_motion");
    auto nnAudio = run("nn_audio");
    ASSERT_TRUE(random.ok() && noise.ok() && nn.ok() && nnAudio.ok());
    EXPECT_GT(value(*noise, "expression.fd"), value(*random, "expression.fd"));
    EXPECT_GT(value(*noise, "expression.variation"), value(*random, "expression.variation"));
    // Stochastic baselines report diversity; deterministic ones do not.
    EXPECT_TRUE(random->stochastic);
    EXPECT_GT(value(*random, "expression.div_samples"), 0.0);
    EXPECT_TRUE(std::isnan(value(*nn, "expression.div_samples")));
    // Significance: the still median against random faces, on L2.
    auto median = run("median");
    ASSERT_TRUE(median.ok());
    evaluator().compare(*median, *noise);
    EXPECT_TRUE(noise->significant.at("expression.l2"));
}

TEST(Baselines, UnknownOrUnsupportedFailWithMessages) {
    BaselineContext ctx;
    ctx.train = corpus().train;
    auto bad = makeBaseline("telepathy", ctx);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("nn_motion"), std::string::npos);
    EXPECT_FALSE(makeBaseline("random_walk", ctx).ok());  // no model
    ModelConfig novq = ModelConfig::studio();
    novq.predictor.noVq = true;
    ctx.model = ModelBundle::create(novq, 1);
    auto walk = makeBaseline("random_walk", ctx);
    ASSERT_FALSE(walk.ok());
    EXPECT_NE(walk.error().message.find("NoVQ"), std::string::npos);
}

TEST(ModelMethod, RandomWalkAndModelProduceSeededMotion) {
    const std::shared_ptr<const ModelBundle> bundle = ModelBundle::create(ModelConfig::studio(), 3);
    BaselineContext ctx;
    ctx.train = corpus().train;
    ctx.model = bundle;
    auto walk = makeBaseline("random_walk", ctx);
    ASSERT_TRUE(walk.ok()) << walk.error().message;
    auto a = (*walk)->predict(evaluator().input(0), 0);
    auto b = (*walk)->predict(evaluator().input(0), 1);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(a->frames(), corpus().test->frames);
    EXPECT_NE(a->data(), b->data());
    ModelMethod ours(bundle, "Ours", 7);
    auto m1 = ours.predict(evaluator().input(1), 0);
    auto m2 = ours.predict(evaluator().input(1), 0);
    ASSERT_TRUE(m1.ok()) << m1.error().message;
    EXPECT_EQ(m1->data(), m2->data());
    EXPECT_EQ(m1->frames(), corpus().test->frames);
}

TEST(Report, WritesTablesCsvJsonAndPlot) {
    EvalReport report;
    report.title = "test report (synthetic corpus: a simulation)";
    report.groundTruth = evaluator().groundTruth();
    report.trainingLag = evaluator().trainingLag();
    Oracle oracle;
    auto ours = evaluator().evaluate(oracle);
    auto median = run("median");
    auto mirror = run("mirror");
    ASSERT_TRUE(ours.ok() && median.ok() && mirror.ok());
    ours->name = "Ours";
    evaluator().compare(*ours, *median);
    evaluator().compare(*ours, *mirror);
    report.table1 = {*median, *mirror, *ours};
    AblationRow row = ablationRowFor(false, "audio");
    EXPECT_EQ(row.label, "a");
    row.scores = *median;
    row.scores.name = "a";
    AblationRow full = ablationRowFor(false, "cross_attention");
    EXPECT_EQ(full.label, "Full");
    full.scores = *ours;
    report.table2 = {row, full};
    EXPECT_EQ(ablationRowFor(true, "concat").label, "NoVQ a+m");
    const std::string dir = test::scratchDir("eval-report");
    ASSERT_TRUE(writeReport(report, dir).ok());
    for (const char* f : {"table1.md", "table1.csv", "report.json", "tlcc.png", "tlcc.svg",
                          "table2.md", "table2.csv"})
        EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(dir) / f)) << f;
    auto md = readFileText(dir + "/table1.md");
    ASSERT_TRUE(md.ok());
    EXPECT_NE(md->find("| *GT* "), std::string::npos);
    EXPECT_NE(md->find("Expr FD ↓ (10³)"), std::string::npos);
    EXPECT_NE(md->find("| Median "), std::string::npos);
    // The oracle beats the median significantly on L2: bold in the reference row.
    EXPECT_NE(md->find("| **0.00** "), std::string::npos);
    auto png = readFileBytes(dir + "/tlcc.png");
    ASSERT_TRUE(png.ok());
    ASSERT_GT(png->size(), 8u);
    EXPECT_EQ((*png)[1], 'P');
    EXPECT_EQ((*png)[2], 'N');
    auto t2 = readFileText(dir + "/table2.md");
    ASSERT_TRUE(t2.ok());
    EXPECT_NE(t2->find("| a | ✓ | ✗ | ✓ | ✗ "), std::string::npos);
}

TEST(Report, SeedsOfOneVariantAreAveragedWithTheirSpread) {
    auto median = run("median");
    auto mirror = run("mirror");
    ASSERT_TRUE(median.ok() && mirror.ok());
    auto mean = meanOverSeeds("a", {*median, *mirror});
    ASSERT_TRUE(mean.ok()) << mean.error().message;
    EXPECT_EQ(mean->name, "a");
    const std::string key = "rotation.l2";
    EXPECT_DOUBLE_EQ(mean->metrics.at(key).value,
                     (median->metrics.at(key).value + mirror->metrics.at(key).value) / 2);
    ASSERT_EQ(mean->replicates.at(key).size(), median->replicates.at(key).size());
    EXPECT_DOUBLE_EQ(mean->replicates.at(key)[3],
                     (median->replicates.at(key)[3] + mirror->replicates.at(key)[3]) / 2);
    EXPECT_LE(mean->metrics.at(key).low, mean->metrics.at(key).high);
    EXPECT_TRUE(mean->significant.empty());
    EXPECT_FALSE(meanOverSeeds("a", {}).ok());
    MethodScores other = *mirror;
    other.replicates[key].pop_back();  // not from the same resamples
    auto mismatch = meanOverSeeds("a", {*median, other});
    ASSERT_FALSE(mismatch.ok());
    EXPECT_NE(mismatch.error().message.find(key), std::string::npos);

    EvalReport report;
    report.groundTruth = evaluator().groundTruth();
    AblationRow row = ablationRowFor(false, "audio");
    row.scores = *mean;
    row.seeds = {*median, *mirror};
    row.bundles = {"a1.lsm", "a2.lsm"};
    AblationRow full = ablationRowFor(false, "cross_attention");
    full.scores = *median;
    full.scores.name = "Ours";
    evaluator().compare(full.scores, row.scores);
    report.table2 = {row, full};
    const std::string md = table2Markdown(report);
    EXPECT_NE(md.find("seeds per row: a 2, Full 1"), std::string::npos) << md;
    const size_t spread = md.find("### Spread over training seeds");
    ASSERT_NE(spread, std::string::npos) << md;
    // The spread row of a: the seed mean within the lower and the higher seed's value.
    const double lo = std::min(median->metrics.at(key).value, mirror->metrics.at(key).value);
    char cell[64];  // formatted as the report does
    std::snprintf(cell, sizeof cell, std::fabs(lo) >= 0.1 ? "[%.2f, " : "[%.3g, ", lo);
    EXPECT_NE(md.find(cell, spread), std::string::npos) << md.substr(spread);
    const std::string csv = reportCsv(report);
    EXPECT_NE(csv.find("table2_seed,\"a bundle 2\",rotation,l2,"), std::string::npos);
    const Json json = reportJson(report);
    EXPECT_EQ(json["table2"][0]["seeds"].size(), 2u);
    EXPECT_EQ(json["table2"][0]["bundles"][1], "a2.lsm");
}

}  // namespace
}  // namespace ls
