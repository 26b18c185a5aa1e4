#include <gtest/gtest.h>

#include <filesystem>

#include "core/base/fileio.h"
#include "core/base/npz.h"
#include "core/model/generator.h"
#include "core/model/modelbundle.h"
#include "core/model/nn/modelstate.h"
#include "tests/testutil.h"

using namespace ls;

namespace {

std::shared_ptr<ModelBundle> tinyBundle(uint64_t seed = 3) {
    ModelConfig c = ModelConfig::studio();
    c.vq.layers = 1;
    c.predictor.fusionLayers = 1;
    c.predictor.speakerLayers = 1;
    return ModelBundle::create(c, seed);
}

Eigen::MatrixXf randomMel(int frames, uint64_t seed) {
    std::srand(unsigned(seed));
    return Eigen::MatrixXf::Random(4 * frames, 128) * 3.0f;
}

}  // namespace

TEST(ModelConfig, JsonRoundTripAndErrors) {
    const ModelConfig studio = ModelConfig::studio();
    auto back = ModelConfig::fromJson(studio.toJson(), "c.json");
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->toJson(), studio.toJson());
    auto reference = ModelConfig::fromJson(Json{{"base", "reference"}}, "r.json");
    ASSERT_TRUE(reference.ok());
    EXPECT_EQ(reference->vq.layers, 12);
    auto typo = ModelConfig::fromJson(Json{{"vq", {{"layer", 3}}}}, "t.json");
    ASSERT_FALSE(typo.ok());
    EXPECT_EQ(typo.error().code, ErrorCode::InvalidArgument);
    EXPECT_NE(typo.error().message.find("t.json.vq.layer"), std::string::npos);
    auto bad = ModelConfig::fromJson(Json{{"predictor", {{"speaker_input", "video"}}}}, "b.json");
    ASSERT_FALSE(bad.ok());
    auto heads = ModelConfig::fromJson(Json{{"vq", {{"heads", 3}}}}, "h.json");
    ASSERT_FALSE(heads.ok());
    EXPECT_NE(heads.error().message.find("divisible"), std::string::npos);
    auto l2 = ModelConfig::fromJson(Json{{"vq", {{"l2_weight", 0.5}}}}, "l2.json");
    ASSERT_TRUE(l2.ok());
    EXPECT_EQ(l2->vq.l2Weight, 0.5);
    EXPECT_EQ(ModelConfig::studio().vq.l2Weight, 1.0);
    EXPECT_EQ(ModelConfig::reference().vq.l2Weight, 0.0);  // the reference's L1 only
    auto negative = ModelConfig::fromJson(Json{{"vq", {{"l2_weight", -1.0}}}}, "n.json");
    ASSERT_FALSE(negative.ok());
    EXPECT_NE(negative.error().message.find("n.json.vq.l2_weight"), std::string::npos);
    auto velocity = ModelConfig::fromJson(Json{{"vq", {{"velocity_weight", 2.0}}}}, "v.json");
    ASSERT_TRUE(velocity.ok());
    EXPECT_EQ(velocity->vq.velocityWeight, 2.0);
    EXPECT_EQ(ModelConfig::reference().vq.velocityWeight, 0.0);
    auto badVelocity = ModelConfig::fromJson(Json{{"vq", {{"velocity_weight", -0.5}}}}, "bv.json");
    ASSERT_FALSE(badVelocity.ok());
    EXPECT_NE(badVelocity.error().message.find("bv.json.vq.velocity_weight"), std::string::npos);
    auto expression = ModelConfig::fromJson(Json{{"vq", {{"expression_weight", 3.0}}}}, "e.json");
    ASSERT_TRUE(expression.ok());
    EXPECT_EQ(expression->vq.expressionWeight, 3.0);
    // Configs and bundles from before the key load as they were trained.
    EXPECT_EQ(ModelConfig::studio().vq.expressionWeight, 1.0);
    auto badExpression =
        ModelConfig::fromJson(Json{{"vq", {{"expression_weight", 0.0}}}}, "be.json");
    ASSERT_FALSE(badExpression.ok());
    EXPECT_NE(badExpression.error().message.find("be.json.vq.expression_weight"),
              std::string::npos);
    auto motionDrop =
        ModelConfig::fromJson(Json{{"predictor", {{"speaker_motion_dropout", 0.5}}}}, "md.json");
    ASSERT_TRUE(motionDrop.ok());
    EXPECT_EQ(motionDrop->predictor.speakerMotionDropout, 0.5);
    EXPECT_EQ(ModelConfig::studio().predictor.speakerMotionDropout, 0.0);
    auto audioOnlyDrop = ModelConfig::fromJson(
        Json{{"predictor", {{"speaker_input", "audio"}, {"speaker_motion_dropout", 0.5}}}},
        "ad.json");
    ASSERT_FALSE(audioOnlyDrop.ok());
    EXPECT_NE(audioOnlyDrop.error().message.find("ad.json.predictor.speaker_motion_dropout"),
              std::string::npos);
    EXPECT_FALSE(ModelConfig::load("no-such-config.json").ok());
}

TEST(ModelBundle, SaveLoadRoundTripIsExact) {
    const std::string dir = test::scratchDir("bundle_roundtrip");
    auto bundle = tinyBundle();
    bundle->setProvenance(Json{{"data", "unit test"}});
    ASSERT_TRUE(bundle->save(dir + "/m.lsm").ok());
    auto loaded = ModelBundle::load(dir + "/m.lsm");
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    EXPECT_EQ((*loaded)->vqHash(), bundle->vqHash());
    EXPECT_EQ((*loaded)->predictorPairedWith(), bundle->vqHash());
    EXPECT_EQ((*loaded)->config().toJson(), bundle->config().toJson());
    EXPECT_EQ((*loaded)->provenance()["data"], "unit test");
    EXPECT_EQ((*loaded)->predictorParameterCount(), bundle->predictorParameterCount());
    // The same model gives the same performance before and after the round trip.
    const Eigen::MatrixXf mel = randomMel(96, 1);
    const MotionSequence speaker(96);
    auto a = Generator::create(bundle, mel, &speaker, 5);
    auto b = Generator::create(*loaded, mel, &speaker, 5);
    ASSERT_TRUE(a.ok() && b.ok());
    bundle->state().vq->eval();
    bundle->state().predictor->eval();
    ASSERT_TRUE(a->generate().ok());
    ASSERT_TRUE(b->generate().ok());
    for (int k = 0; k < a->windowCount(); ++k)
        EXPECT_EQ(a->tokens()[size_t(k)].code, b->tokens()[size_t(k)].code);
    EXPECT_TRUE(a->motion().data().isApprox(b->motion().data()));
}

TEST(ModelBundle, BadBundlesGetNamedErrors) {
    const std::string dir = test::scratchDir("bundle_bad");
    auto bundle = tinyBundle();
    const std::string good = dir + "/good.lsm";
    ASSERT_TRUE(bundle->save(good).ok());
    const std::vector<uint8_t> bytes = *readFileBytes(good);

    // Truncated.
    ASSERT_TRUE(writeFileAtomic(dir + "/cut.lsm", bytes.data(), bytes.size() / 2).ok());
    auto cut = ModelBundle::load(dir + "/cut.lsm");
    ASSERT_FALSE(cut.ok());
    EXPECT_NE(cut.error().message.find("cut.lsm"), std::string::npos);
    // Not a bundle at all.
    ASSERT_TRUE(writeFileAtomic(dir + "/junk.lsm", std::string("hello")).ok());
    EXPECT_FALSE(ModelBundle::load(dir + "/junk.lsm").ok());
    NpzArchive stats;
    stats["x"] = NpyArray::fromFloats({1}, {1.0f});
    ASSERT_TRUE(writeNpz(dir + "/stats.npz", stats).ok());
    auto notBundle = ModelBundle::load(dir + "/stats.npz");
    ASSERT_FALSE(notBundle.ok());
    EXPECT_NE(notBundle.error().message.find("not a model bundle"), std::string::npos);

    NpzArchive archive = *readNpz(good);
    // Corrupted weights: the stored hash no longer matches.
    {
        NpzArchive corrupt = archive;
        NpyArray& t = corrupt.at("vq/quantizer.codebook");
        reinterpret_cast<float*>(t.bytes.data())[0] += 1.0f;
        ASSERT_TRUE(writeNpz(dir + "/corrupt.lsm", corrupt).ok());
        auto r = ModelBundle::load(dir + "/corrupt.lsm");
        ASSERT_FALSE(r.ok());
        EXPECT_EQ(r.error().code, ErrorCode::Format);
        EXPECT_NE(r.error().message.find("corrupt"), std::string::npos);
    }
    // A predictor trained against another VQ-VAE.
    {
        auto other = tinyBundle(4);
        other->state().predictorPairedWith = "0123456789abcdef";
        ASSERT_TRUE(other->save(dir + "/unpaired.lsm").ok());
        auto r = ModelBundle::load(dir + "/unpaired.lsm");
        ASSERT_FALSE(r.ok());
        EXPECT_EQ(r.error().code, ErrorCode::Mismatch);
        EXPECT_NE(r.error().message.find("unpaired.lsm"), std::string::npos);
    }
    // Meta says another configuration than the tensors hold.
    {
        NpzArchive wrong = archive;
        Json meta = Json::parse(wrong.at("meta").strings[0]);
        meta["config"]["vq"]["hidden"] = 64;
        wrong.at("meta") = NpyArray::fromStrings({1}, {meta.dump()});
        ASSERT_TRUE(writeNpz(dir + "/otherconfig.lsm", wrong).ok());
        auto r = ModelBundle::load(dir + "/otherconfig.lsm");
        ASSERT_FALSE(r.ok());
        EXPECT_EQ(r.error().code, ErrorCode::Shape);
        EXPECT_NE(r.error().message.find("expected shape"), std::string::npos);
    }
    // A newer format version.
    {
        NpzArchive newer = archive;
        Json meta = Json::parse(newer.at("meta").strings[0]);
        meta["version"] = 99;
        newer.at("meta") = NpyArray::fromStrings({1}, {meta.dump()});
        ASSERT_TRUE(writeNpz(dir + "/newer.lsm", newer).ok());
        auto r = ModelBundle::load(dir + "/newer.lsm");
        ASSERT_FALSE(r.ok());
        EXPECT_EQ(r.error().code, ErrorCode::Unsupported);
    }
    // NaN weights.
    {
        NpzArchive nan = archive;
        NpyArray& t = nan.at("predictor/head.bias");
        reinterpret_cast<float*>(t.bytes.data())[0] = std::nanf("");
        ASSERT_TRUE(writeNpz(dir + "/nan.lsm", nan).ok());
        auto r = ModelBundle::load(dir + "/nan.lsm");
        ASSERT_FALSE(r.ok());
        EXPECT_EQ(r.error().code, ErrorCode::Value);
    }
}
