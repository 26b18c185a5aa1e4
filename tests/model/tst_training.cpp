#include <gtest/gtest.h>

#include <filesystem>

#include "core/model/generator.h"
#include "core/model/modelbundle.h"
#include "core/model/nn/modelstate.h"
#include "core/model/trainer.h"
#include "core/motion/l2ldataset.h"
#include "tests/model/tinyconfig.h"
#include "tests/testutil.h"

using namespace ls;

namespace {

ModelConfig tinyConfig() {
    return test::tinyModelConfig(30, 30, 10, 10);
}

// A tiny L2L folder with structured (learnable) motion.
std::string tinyDataset(const std::string& name) {
    const std::string dir = test::scratchDir(name);
    L2LSplit s;
    s.count = 12;
    s.listener.resize(size_t(s.count) * 64 * 56);
    s.speaker.resize(s.listener.size());
    s.audio.resize(size_t(s.count) * 256 * 128);
    for (int i = 0; i < s.count; ++i)
        for (int t = 0; t < 64; ++t)
            for (int c = 0; c < 56; ++c) {
                const size_t at = (size_t(i) * 64 + size_t(t)) * 56 + size_t(c);
                s.listener[at] = float(std::sin(0.2 * t + 0.5 * i + c));
                s.speaker[at] = float(std::cos(0.1 * t + i + 0.3 * c));
            }
    for (size_t a = 0; a < s.audio.size(); ++a)
        s.audio[a] = float((a * 2654435761u) % 1000) / 100.0f;
    EXPECT_TRUE(writeL2LSplit(dir, "train", s).ok());
    return dir;
}

}  // namespace

TEST(Training, TinyModelOverfitsATinyBatch) {
    torch::manual_seed(0);
    const ModelConfig c = tinyConfig();
    nn::VqVae vq(c.vq);
    const torch::Tensor x = torch::randn({4, 32, 56}).cumsum(1) * 0.2;  // smooth-ish motion
    torch::optim::AdamW opt(vq->parameters(), torch::optim::AdamWOptions(3e-3));
    double first = 0, last = 0;
    for (int step = 0; step < 300; ++step) {
        const nn::VqOutput out = vq(x);
        const torch::Tensor loss = nn::motionL1Loss(out.reconstruction, x) + out.quantLoss;
        opt.zero_grad();
        loss.backward();
        opt.step();
        if (step == 0)
            first = loss.item<double>();
        last = loss.item<double>();
    }
    std::printf("VQ-VAE loss on a fixed batch: %.4f -> %.4f\n", first, last);
    EXPECT_LT(last, first / 3.0);

    nn::Predictor predictor(c.predictor, c.vq.codebookSize);
    const torch::Tensor audio = torch::randn({16, 160, 128}), motion = torch::randn({16, 40, 56});
    const torch::Tensor past = torch::randint(0, 32, {16, 4}), target = torch::randint(0, 32, {16});
    const torch::Tensor visible = torch::ones({16, 4}, torch::kBool);
    torch::optim::Adam popt(predictor->parameters(), torch::optim::AdamOptions(3e-3));
    for (int step = 0; step < 200; ++step) {
        const torch::Tensor logits =
            predictor(predictor->speakerEncoder()(audio, motion), past, visible);
        const torch::Tensor loss = torch::nn::functional::cross_entropy(logits, target);
        popt.zero_grad();
        loss.backward();
        popt.step();
        if (step == 0)
            first = loss.item<double>();
        last = loss.item<double>();
    }
    std::printf("predictor cross-entropy on a fixed batch: %.4f -> %.4f\n", first, last);
    EXPECT_LT(last, first / 5.0);
}

TEST(Training, TwoStagesCheckpointResumeAndReproducibility) {
    const std::string data = tinyDataset("train_data");
    const std::string out = test::scratchDir("train_out");
    TrainOptions o;
    o.dataDir = data;
    o.config = tinyConfig();
    o.outPath = out + "/a.lsm";
    int reports = 0;
    auto a = trainModel(o, nullProgress(), [&](const TrainReport& r) { ++reports; });
    ASSERT_TRUE(a.ok()) << a.error().message;
    EXPECT_EQ(a->vqSteps, 30);
    EXPECT_EQ(a->predictorSteps, 30);
    EXPECT_GT(reports, 4);
    auto bundle = ModelBundle::load(o.outPath);
    ASSERT_TRUE(bundle.ok()) << bundle.error().message;
    EXPECT_EQ((*bundle)->provenance()["vq_steps"], 30);
    EXPECT_FALSE(std::filesystem::exists(o.outPath + ".ckpt"));

    // The same seed again gives the same VQ-VAE (up to floating-point reduction order).
    o.outPath = out + "/b.lsm";
    ASSERT_TRUE(trainModel(o, nullProgress(), nullptr).ok());
    auto again = ModelBundle::load(o.outPath);
    ASSERT_TRUE(again.ok());
    const torch::Tensor ca = (*bundle)->state().vq->codeVectors();
    const torch::Tensor cb = (*again)->state().vq->codeVectors();
    EXPECT_TRUE(torch::allclose(ca, cb, 1e-4, 1e-5));

    // Cancelled mid-way (Ctrl-C): a checkpoint is saved; --resume finishes the run.
    o.outPath = out + "/c.lsm";
    test::CancelAfter cancel(15);
    auto interrupted = trainModel(o, cancel, nullptr);
    ASSERT_TRUE(interrupted.ok()) << interrupted.error().message;
    EXPECT_TRUE(interrupted->interrupted);
    ASSERT_TRUE(std::filesystem::exists(o.outPath + ".ckpt"));
    o.resumePath = o.outPath + ".ckpt";
    auto resumed = trainModel(o, nullProgress(), nullptr);
    ASSERT_TRUE(resumed.ok()) << resumed.error().message;
    EXPECT_TRUE(ModelBundle::load(o.outPath).ok());

    // Resuming with another architecture is refused.
    o.resumePath = out + "/a.lsm";
    o.config.vq.hidden = 32;
    auto wrong = trainModel(o, nullProgress(), nullptr);
    ASSERT_FALSE(wrong.ok());
    EXPECT_EQ(wrong.error().code, ErrorCode::Mismatch);
}

// The predictor's best weights so far travel in its checkpoints: a run interrupted in stage 2
// and resumed ends no worse than the best validation loss before the interruption.
TEST(Training, AResumedRunKeepsTheBestPredictorOfTheInterruptedOne) {
    const std::string data = tinyDataset("train_best_data");
    const std::string out = test::scratchDir("train_best_out");
    TrainOptions o;
    o.dataDir = data;
    o.config = tinyConfig();
    o.outPath = out + "/m.lsm";
    test::CancelAfter cancel(30 + 15);  // progress counts both stages: predictor step 15
    auto interrupted = trainModel(o, cancel, nullptr);
    ASSERT_TRUE(interrupted.ok()) << interrupted.error().message;
    ASSERT_TRUE(interrupted->interrupted);
    EXPECT_EQ(interrupted->predictorSteps, 15);
    auto checkpoint = ModelBundle::load(o.outPath + ".ckpt");
    ASSERT_TRUE(checkpoint.ok()) << checkpoint.error().message;
    const auto& training = (*checkpoint)->state().training;
    ASSERT_TRUE(training.contains("best_validation"));
    const double best = training["best_validation"].get<double>();
    EXPECT_EQ((*checkpoint)->state().blobs.count("predictor_best"), 1u);

    o.resumePath = o.outPath + ".ckpt";
    auto resumed = trainModel(o, nullProgress(), nullptr);
    ASSERT_TRUE(resumed.ok()) << resumed.error().message;
    EXPECT_EQ(resumed->predictorSteps, 30);
    EXPECT_LE(resumed->predictorValidationLoss, best + 1e-9);
}

TEST(Training, BadDataGetsNamedErrors) {
    TrainOptions o;
    o.dataDir = test::scratchDir("train_empty");
    o.config = tinyConfig();
    o.outPath = o.dataDir + "/m.lsm";
    auto r = trainModel(o, nullProgress(), nullptr);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("train"), std::string::npos);
}

TEST(Training, VqFromReusesTheVqVaeAndTrainsOnlyThePredictor) {
    const std::string data = tinyDataset("train_vqfrom_data");
    const std::string out = test::scratchDir("train_vqfrom_out");
    TrainOptions o;
    o.dataDir = data;
    o.config = tinyConfig();
    o.outPath = out + "/full.lsm";
    ASSERT_TRUE(trainModel(o, nullProgress(), nullptr).ok());
    auto full = ModelBundle::load(o.outPath);
    ASSERT_TRUE(full.ok());

    // An audio-only variant on the same VQ-VAE: stage 1 skipped, same VQ hash, paired.
    o.config.predictor.speakerInput = SpeakerInput::Audio;
    o.vqFromPath = out + "/full.lsm";
    o.outPath = out + "/audio.lsm";
    auto audio = trainModel(o, nullProgress(), nullptr);
    ASSERT_TRUE(audio.ok()) << audio.error().message;
    EXPECT_EQ(audio->vqSteps, 0);
    EXPECT_EQ(audio->predictorSteps, 30);
    auto variant = ModelBundle::load(o.outPath);
    ASSERT_TRUE(variant.ok()) << variant.error().message;
    EXPECT_EQ((*variant)->vqHash(), (*full)->vqHash());
    EXPECT_EQ((*variant)->provenance()["vq_from"]["id"], (*full)->id());
    EXPECT_EQ((*variant)->listenerStats().mean, (*full)->listenerStats().mean);
    EXPECT_EQ((*variant)->listenerStats().std, (*full)->listenerStats().std);

    // Another VQ-VAE config cannot reuse it.
    o.config.vq.codebookSize = 16;
    o.outPath = out + "/wrong.lsm";
    auto wrong = trainModel(o, nullProgress(), nullptr);
    ASSERT_FALSE(wrong.ok());
    EXPECT_EQ(wrong.error().code, ErrorCode::Mismatch);
    EXPECT_NE(wrong.error().message.find("full.lsm"), std::string::npos);
}

// Factored codes (vq.face_codes) through both stages, a bundle and generation: the dead-code
// restarts count each codebook's codes, the bundle loads with the same structure and
// generation draws codes over the whole product.
TEST(Training, FactoredCodesTrainSaveAndGenerate) {
    const std::string data = tinyDataset("train_factored_data");
    const std::string out = test::scratchDir("train_factored_out");
    TrainOptions o;
    o.dataDir = data;
    o.config = tinyConfig();
    o.config.vq.codebookSize = 32;
    o.config.vq.faceCodes = 4;
    o.config.vq.restartEvery = 10;
    o.outPath = out + "/f.lsm";
    auto r = trainModel(o, nullProgress(), nullptr);
    ASSERT_TRUE(r.ok()) << r.error().message;
    auto bundle = ModelBundle::load(o.outPath);
    ASSERT_TRUE(bundle.ok()) << bundle.error().message;
    EXPECT_EQ((*bundle)->config().vq.faceCodes, 4);
    EXPECT_TRUE((*bundle)->state().vq->factored());
    const int rest = (*bundle)->restCode();
    EXPECT_GE(rest, 0);
    EXPECT_LT(rest, 32);

    const int frames = 96;
    const Eigen::MatrixXf mel = Eigen::MatrixXf::Random(4 * frames, 128) * 20.0f;
    MotionSequence speaker(frames);
    auto g = Generator::create(*bundle, mel, &speaker, 5);
    ASSERT_TRUE(g.ok()) << g.error().message;
    ASSERT_TRUE(g->generate().ok());
    for (const TokenEntry& e : g->tokens()) {
        EXPECT_GE(e.code, 0);
        EXPECT_LT(e.code, 32);
    }
    const auto motion = g->motion();
    EXPECT_EQ(motion.frames(), frames);
    EXPECT_TRUE(motion.data().allFinite());
}
