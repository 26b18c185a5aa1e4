#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "core/model/modelconfig.h"
#include "core/model/nn/layers.h"
#include "core/model/nn/predictor.h"
#include "core/model/nn/vqvae.h"

using namespace ls;

TEST(Modules, ReferenceParameterCounts) {
    const ModelConfig c = ModelConfig::reference();
    nn::VqVae vq(c.vq);
    nn::Predictor predictor(c.predictor, c.vq.codebookSize);
    const double vqParams = double(nn::parameterCount(*vq));
    const double predictorParams = double(nn::parameterCount(*predictor));
    std::printf("reference: VQ-VAE %.3f M, predictor %.3f M parameters\n", vqParams / 1e6,
                predictorParams / 1e6);
    EXPECT_NEAR(vqParams / 1e6, 13.03, 0.13);       // REFERENCE.md: ~13.03 M
    EXPECT_NEAR(predictorParams / 1e6, 5.2, 0.26);  // REFERENCE.md: ~5.2 M used
}

TEST(Modules, StudioIsMuchSmaller) {
    const ModelConfig c = ModelConfig::studio();
    nn::VqVae vq(c.vq);
    nn::Predictor predictor(c.predictor, c.vq.codebookSize);
    std::printf("studio: VQ-VAE %.3f M, predictor %.3f M parameters\n",
                nn::parameterCount(*vq) / 1e6, nn::parameterCount(*predictor) / 1e6);
    EXPECT_LT(nn::parameterCount(*vq), 2'000'000);
    EXPECT_LT(nn::parameterCount(*predictor), 2'000'000);
}

TEST(Modules, VqVaeShapesAndStraightThrough) {
    const ModelConfig c = ModelConfig::studio();
    nn::VqVae vq(c.vq);
    const torch::Tensor x = torch::randn({3, 32, 56});
    const nn::VqOutput out = vq(x);
    EXPECT_EQ(out.reconstruction.sizes(), (std::vector<int64_t>{3, 32, 56}));
    EXPECT_EQ(out.indices.sizes(), (std::vector<int64_t>{3, 4}));
    EXPECT_EQ(out.quantLoss.dim(), 0);
    const torch::Tensor loss = nn::motionL1Loss(out.reconstruction, x) + out.quantLoss;
    loss.backward();
    // Gradients reach the encoder through the straight-through estimator.
    bool encoderHasGrad = false;
    for (const auto& p : vq->named_parameters())
        if (p.key().rfind("encoder.", 0) == 0 && p.value().grad().defined() &&
            p.value().grad().abs().sum().item<double>() > 0)
            encoderHasGrad = true;
    EXPECT_TRUE(encoderHasGrad);
    vq->eval();
    torch::NoGradGuard noGrad;
    const torch::Tensor idx = vq->encodeIndices(x);
    EXPECT_EQ(idx.sizes(), (std::vector<int64_t>{3, 4}));
    EXPECT_EQ(vq->decodeIndices(idx).sizes(), (std::vector<int64_t>{3, 32, 56}));
    EXPECT_EQ(vq->decodeIndices(torch::zeros({1, 8}, torch::kLong)).sizes(),
              (std::vector<int64_t>{1, 64, 56}));
}

TEST(Modules, PredictorShapesForEveryVariant) {
    for (SpeakerInput input : {SpeakerInput::Audio, SpeakerInput::Motion, SpeakerInput::Concat,
                               SpeakerInput::CrossAttention}) {
        for (bool noVq : {false, true}) {
            ModelConfig c = ModelConfig::studio();
            c.predictor.speakerInput = input;
            c.predictor.noVq = noVq;
            nn::Predictor predictor(c.predictor, c.vq.codebookSize);
            const int64_t f = c.predictor.speakerFrames();
            const torch::Tensor speaker = predictor->speakerEncoder()(torch::randn({2, 4 * f, 128}),
                                                                      torch::randn({2, f, 56}));
            EXPECT_EQ(speaker.sizes(), (std::vector<int64_t>{2, 5, c.predictor.fusionHidden}))
                << speakerInputName(input);
            const torch::Tensor past =
                noVq ? torch::randn({2, 4, 8 * 56}) : torch::randint(0, c.vq.codebookSize, {2, 4});
            const torch::Tensor visible =
                torch::tensor({1, 1, 0, 0, 1, 1, 1, 1}, torch::kBool).view({2, 4});
            const torch::Tensor out = predictor(speaker, past, visible);
            EXPECT_EQ(out.size(1), noVq ? 8 * 56 : c.vq.codebookSize) << speakerInputName(input);
        }
    }
}

TEST(Modules, PredictorStepperMatchesTheModule) {
    for (int layers : {1, 3}) {
        ModelConfig c = ModelConfig::studio();
        c.predictor.fusionLayers = layers;
        nn::Predictor predictor(c.predictor, c.vq.codebookSize);
        predictor->eval();
        torch::NoGradGuard noGrad;
        const int64_t p = c.predictor.pastTokens, windows = 6;
        const torch::Tensor speaker = torch::randn({windows, p + 1, c.predictor.fusionHidden});
        nn::PredictorStepper stepper(*predictor);
        stepper.setSpeaker(speaker);
        EXPECT_EQ(stepper.windows(), windows);
        const std::vector<std::vector<int64_t>> pasts = {
            {-1, -1, -1, -1}, {-1, -1, 5, 17}, {3, 0, 127, 64}, {9, 9, 9, -1}};
        for (int64_t k = 0; k < windows; ++k) {
            for (const auto& codes : pasts) {
                torch::Tensor past = torch::zeros({1, p}, torch::kLong);
                torch::Tensor visible = torch::zeros({1, p}, torch::kBool);
                for (int64_t j = 0; j < p; ++j)
                    if (codes[size_t(j)] >= 0) {
                        past[0][j] = codes[size_t(j)];
                        visible[0][j] = true;
                    }
                const torch::Tensor expected = predictor(speaker.narrow(0, k, 1), past, visible)[0];
                const torch::Tensor got = stepper.logits(k, codes.data());
                ASSERT_EQ(got.sizes(), expected.sizes());
                EXPECT_LT((got - expected).abs().max().item<double>(), 1e-4)
                    << layers << " layers, window " << k;
            }
        }
    }
}

// nn::batchedMatmul against torch::matmul: values and both gradients, for b as given and used
// transposed, with non-contiguous inputs (as attention passes them), and the fallback dtypes.
TEST(Modules, BatchedMatmulMatchesTorchMatmulAndItsGradients) {
    torch::manual_seed(3);
    for (const bool transposeB : {false, true}) {
        for (const auto& shape :
             std::vector<std::array<int64_t, 4>>{{6, 5, 7, 3}, {64, 32, 32, 32}, {3, 1, 9, 40}}) {
            const int64_t n = shape[0], m = shape[1], k = shape[2], p = shape[3];
            // Non-contiguous: built transposed and transposed back.
            const torch::Tensor a0 = torch::randn({n, k, m}).transpose(1, 2).requires_grad_(true);
            const torch::Tensor b0 = (transposeB ? torch::randn({n, k, p}).transpose(1, 2)
                                                 : torch::randn({n, p, k}).transpose(1, 2))
                                         .requires_grad_(true);
            const torch::Tensor a1 = a0.detach().clone().requires_grad_(true);
            const torch::Tensor b1 = b0.detach().clone().requires_grad_(true);
            const torch::Tensor out = ls::nn::batchedMatmul(a0, b0, transposeB);
            const torch::Tensor expected = torch::matmul(a1, transposeB ? b1.transpose(1, 2) : b1);
            ASSERT_EQ(out.sizes(), expected.sizes());
            EXPECT_TRUE(torch::allclose(out, expected, 1e-5, 1e-5));
            const torch::Tensor weight = torch::randn_like(expected);
            (out * weight).sum().backward();
            (expected * weight).sum().backward();
            EXPECT_TRUE(torch::allclose(a0.grad(), a1.grad(), 1e-5, 1e-5));
            EXPECT_TRUE(torch::allclose(b0.grad(), b1.grad(), 1e-5, 1e-5));
        }
    }
    // Only one side needs a gradient.
    const torch::Tensor a = torch::randn({4, 3, 5});
    const torch::Tensor b = torch::randn({4, 5, 2}).requires_grad_(true);
    ls::nn::batchedMatmul(a, b, false).sum().backward();
    EXPECT_TRUE(
        torch::allclose(b.grad(), torch::matmul(a.transpose(1, 2), torch::ones({4, 3, 2}))));
    // float64 takes torch::matmul.
    const torch::Tensor ad = torch::randn({2, 3, 4}, torch::kDouble),
                        bd = torch::randn({2, 4, 5}, torch::kDouble);
    EXPECT_TRUE(torch::equal(ls::nn::batchedMatmul(ad, bd, false), torch::matmul(ad, bd)));
}
