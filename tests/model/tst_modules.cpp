#include <gtest/gtest.h>
#include <omp.h>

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

// A factored VQ-VAE (vq.face_codes): code h * F + f decodes the head rotation from head code h
// alone and the expression and jaw from face code f alone.
TEST(Modules, FactoredCodesKeepTheHeadAndTheFaceApart) {
    ModelConfig c = ModelConfig::studio();
    c.vq.layers = 1;
    c.vq.codebookSize = 32;
    c.vq.faceCodes = 4;
    ASSERT_TRUE(c.validate("f").ok());
    nn::VqVae vq(c.vq);
    const torch::Tensor x = torch::randn({3, 32, 56});
    const nn::VqOutput out = vq(x);
    EXPECT_EQ(out.reconstruction.sizes(), (std::vector<int64_t>{3, 32, 56}));
    EXPECT_EQ(out.latents.sizes(), (std::vector<int64_t>{3, 4, 2 * c.vq.codeDim}));
    EXPECT_GE(out.indices.min().item<int64_t>(), 0);
    EXPECT_LT(out.indices.max().item<int64_t>(), 32);
    // The reconstruction alone reaches both halves' decoders and (straight through) encoders.
    nn::motionL1Loss(out.reconstruction, x).backward();
    for (const char* prefix : {"encoder.", "face_encoder.", "decoder.", "face_decoder."}) {
        bool hasGrad = false;
        for (const auto& p : vq->named_parameters())
            if (p.key().rfind(prefix, 0) == 0 && p.value().grad().defined() &&
                p.value().grad().abs().sum().item<double>() > 0)
                hasGrad = true;
        EXPECT_TRUE(hasGrad) << prefix;
    }
    vq->eval();
    torch::NoGradGuard noGrad;
    EXPECT_TRUE(torch::equal(vq->encodeIndices(x), vq(x).indices));
    // Codes 4h + f: 9 = (2, 1), 10 = (2, 2), 13 = (3, 1).
    const torch::Tensor a = vq->decodeIndices(torch::full({1, 4}, 9, torch::kLong));
    const torch::Tensor sameHead = vq->decodeIndices(torch::full({1, 4}, 10, torch::kLong));
    const torch::Tensor sameFace = vq->decodeIndices(torch::full({1, 4}, 13, torch::kLong));
    const auto rotation = [](const torch::Tensor& m) { return m.slice(2, 50, 53); };
    const auto face = [](const torch::Tensor& m) {
        return torch::cat({m.slice(2, 0, 50), m.slice(2, 53, 56)}, 2);
    };
    EXPECT_TRUE(torch::equal(rotation(a), rotation(sameHead)));
    EXPECT_FALSE(torch::equal(face(a), face(sameHead)));
    EXPECT_TRUE(torch::equal(face(a), face(sameFace)));
    EXPECT_FALSE(torch::equal(rotation(a), rotation(sameFace)));
    // Through the decoders' runners, as generation decodes.
    const nn::VqDecoderRunners runners = vq->makeDecoderRunners();
    ASSERT_TRUE(runners.face);
    const torch::Tensor idx = torch::randint(32, {2, 4}, torch::kLong);
    EXPECT_LT(
        (vq->decodeIndices(idx, &runners) - vq->decodeIndices(idx)).abs().max().item<double>(),
        1e-4);
    // Code vectors: row 4h + f is head code h beside face code f.
    const torch::Tensor book = vq->codeVectors();
    ASSERT_EQ(book.sizes(), (std::vector<int64_t>{32, 2 * c.vq.codeDim}));
    const torch::Tensor v9 = vq->codeVectors()[9];
    EXPECT_TRUE(torch::equal(v9.narrow(0, 0, c.vq.codeDim), book[10].narrow(0, 0, c.vq.codeDim)));
    EXPECT_TRUE(torch::equal(v9.narrow(0, c.vq.codeDim, c.vq.codeDim),
                             book[13].narrow(0, c.vq.codeDim, c.vq.codeDim)));
    // Dead codes: only code 9 used, so the other 7 head codes and 3 face codes move.
    torch::Tensor usage = torch::zeros({32}, torch::kLong);
    usage[9] = 5;
    EXPECT_EQ(vq->restartDeadCodes(usage, out.latents.reshape({-1, 2 * c.vq.codeDim})), 7 + 3);
    EXPECT_TRUE(torch::equal(vq->codeVectors()[9], v9));

    ModelConfig bad = c;
    for (int faceCodes : {1, 5, 32, -2}) {
        bad.vq.faceCodes = faceCodes;
        const Status s = bad.validate("bad.json");
        ASSERT_FALSE(s.ok()) << faceCodes;
        EXPECT_NE(s.error().message.find("bad.json.vq.face_codes"), std::string::npos);
    }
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

TEST(Modules, PredictorStepperBlocksGiveTheSameBitsHoweverTheyArrive) {
    const ModelConfig c = ModelConfig::studio();
    nn::Predictor predictor(c.predictor, c.vq.codebookSize);
    predictor->eval();
    torch::NoGradGuard noGrad;
    const int64_t p = c.predictor.pastTokens;
    const torch::Tensor first = torch::randn({3, p + 1, c.predictor.fusionHidden});
    const torch::Tensor second = torch::randn({4, p + 1, c.predictor.fusionHidden});
    nn::PredictorStepper whole(*predictor);
    whole.appendSpeaker(first);
    whole.appendSpeaker(second);
    // The second block encoded by a stepper of its own (the rest of a clip), then handed over.
    nn::PredictorStepper head(*predictor), rest(*predictor, 3);
    head.setSpeaker(first);
    rest.appendSpeaker(second);
    EXPECT_EQ(rest.firstWindow(), 3);
    EXPECT_EQ(rest.windows(), 7);
    const int64_t past[4] = {-1, 2, 9, 40};
    EXPECT_TRUE(torch::equal(rest.logits(5, past), whole.logits(5, past)));
    EXPECT_THROW(rest.logits(1, past), c10::Error);
    head.appendBlocksOf(std::move(rest));
    EXPECT_EQ(head.windows(), 7);
    EXPECT_EQ(rest.windows(), 3);
    for (int64_t k = 0; k < 7; ++k) {
        EXPECT_TRUE(torch::equal(head.logits(k, past), whole.logits(k, past))) << k;
        EXPECT_TRUE(torch::equal(head.guidedLogits(k, past), whole.guidedLogits(k, past))) << k;
    }
    nn::PredictorStepper elsewhere(*predictor, 5);
    EXPECT_THROW(head.appendBlocksOf(std::move(elsewhere)), c10::Error);
}

TEST(Modules, PredictorStepperMatchesTheModule) {
    // The studio configuration with one and three layers, the reference one (5 layers, 10
    // heads, FFN narrower than the width), and (-2) factored codes over two layers.
    for (int layers : {1, 3, 0, -2}) {
        ModelConfig c = layers != 0 ? ModelConfig::studio() : ModelConfig::reference();
        if (layers != 0)
            c.predictor.fusionLayers = std::abs(layers);
        if (layers < 0) {
            c.vq.codebookSize = 256;
            c.vq.faceCodes = 16;
        }
        nn::Predictor predictor(c.predictor, c.vq.codebookSize, c.vq.faceCodes);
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
                // The guided step: the same row, and the null speaker's (zero features).
                const torch::Tensor expectedNull =
                    predictor(torch::zeros_like(speaker.narrow(0, k, 1)), past, visible)[0];
                const torch::Tensor pair = stepper.guidedLogits(k, codes.data());
                ASSERT_EQ(pair.size(0), 2);
                EXPECT_LT((pair[0] - expected).abs().max().item<double>(), 1e-4)
                    << layers << " layers, window " << k;
                EXPECT_LT((pair[1] - expectedNull).abs().max().item<double>(), 1e-4)
                    << layers << " layers, window " << k << " (null speaker)";
                // Factored codes: the part logits (H head, then F face) sum to every code's
                // logit, unguided and guided; a single codebook has none.
                if (c.vq.faceCodes <= 0) {
                    EXPECT_EQ(stepper.partCount(), 0);
                    EXPECT_FALSE(stepper.logitParts(k, codes.data()).defined());
                    continue;
                }
                const int64_t f = c.vq.faceCodes, h = c.vq.codebookSize / f;
                ASSERT_EQ(stepper.partCount(), h + f);
                const torch::Tensor parts = stepper.logitParts(k, codes.data());
                const torch::Tensor guidedParts = stepper.guidedLogitParts(k, codes.data());
                ASSERT_EQ(parts.sizes(), torch::IntArrayRef({h + f}));
                ASSERT_EQ(guidedParts.sizes(), torch::IntArrayRef({2, h + f}));
                auto sums = [&](const torch::Tensor& x) {
                    return (x.narrow(0, 0, h).unsqueeze(1) + x.narrow(0, h, f).unsqueeze(0))
                        .reshape({-1});
                };
                EXPECT_LT((sums(parts) - expected).abs().max().item<double>(), 1e-4);
                EXPECT_LT((sums(guidedParts[0]) - expected).abs().max().item<double>(), 1e-4);
                EXPECT_LT((sums(guidedParts[1]) - expectedNull).abs().max().item<double>(), 1e-4);
            }
        }
    }
}

// A guided step runs its two sequences on two threads where OpenMP allows two: the bits are
// those of one thread, and its speaker row is the unguided step's, bit for bit (a resample
// re-derives windows that generation derived inside a parallel region, on one thread).
TEST(Modules, PredictorStepperGivesTheSameBitsOnOneOrTwoThreads) {
    const ModelConfig c = ModelConfig::studio();
    nn::Predictor predictor(c.predictor, c.vq.codebookSize);
    predictor->eval();
    torch::NoGradGuard noGrad;
    const int64_t p = c.predictor.pastTokens;
    nn::PredictorStepper stepper(*predictor);
    stepper.setSpeaker(torch::randn({5, p + 1, c.predictor.fusionHidden}));
    const int before = omp_get_max_threads();
    const std::vector<std::vector<int64_t>> pasts = {{-1, -1, -1, -1}, {3, 0, 127, 64}};
    for (int64_t k = 0; k < 5; ++k) {
        for (const auto& past : pasts) {
            omp_set_num_threads(2);
            const torch::Tensor two = stepper.guidedLogits(k, past.data());
            omp_set_num_threads(1);
            const torch::Tensor one = stepper.guidedLogits(k, past.data());
            const torch::Tensor alone = stepper.logits(k, past.data());
            EXPECT_TRUE(torch::equal(two, one)) << "window " << k;
            EXPECT_TRUE(torch::equal(one[0], alone)) << "window " << k;
        }
    }
    omp_set_num_threads(before);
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

TEST(Modules, DenseMatchesTorchLinearAndItsGradients) {
    torch::manual_seed(4);
    // Shapes: a row, a batch of sequences, a non-contiguous input, no bias.
    struct Case {
        std::vector<int64_t> x;
        int64_t out;
        bool bias, transposed;
    };
    for (const Case& c : std::vector<Case>{{{1, 7}, 5, true, false},
                                           {{3, 40, 56}, 400, true, false},
                                           {{2, 33, 9}, 17, true, true},
                                           {{64, 256}, 200, false, false}}) {
        std::vector<int64_t> shape = c.x;
        if (c.transposed)
            std::swap(shape[shape.size() - 2], shape[shape.size() - 1]);
        torch::Tensor x0 = torch::randn(shape);
        if (c.transposed)
            x0 = x0.transpose(-2, -1);
        x0.requires_grad_(true);
        const int64_t in = c.x.back();
        const torch::Tensor w0 = torch::randn({c.out, in}).requires_grad_(true);
        const torch::Tensor b0 =
            c.bias ? torch::randn({c.out}).requires_grad_(true) : torch::Tensor();
        const torch::Tensor x1 = x0.detach().clone().requires_grad_(true);
        const torch::Tensor w1 = w0.detach().clone().requires_grad_(true);
        const torch::Tensor b1 =
            c.bias ? b0.detach().clone().requires_grad_(true) : torch::Tensor();
        const torch::Tensor out = ls::nn::dense(x0, w0, b0);
        const torch::Tensor expected = torch::nn::functional::linear(x1, w1, b1);
        ASSERT_EQ(out.sizes(), expected.sizes());
        EXPECT_TRUE(torch::allclose(out, expected, 1e-4, 1e-4));
        const torch::Tensor g = torch::randn_like(expected);
        (out * g).sum().backward();
        (expected * g).sum().backward();
        EXPECT_TRUE(torch::allclose(x0.grad(), x1.grad(), 1e-4, 1e-4));
        EXPECT_TRUE(torch::allclose(w0.grad(), w1.grad(), 1e-4, 1e-4));
        if (c.bias) {
            EXPECT_TRUE(torch::allclose(b0.grad(), b1.grad(), 1e-4, 1e-4));
        }
    }
    // Without gradients (inference) the same values; float64 takes libtorch's linear.
    {
        c10::InferenceMode inference;
        const torch::Tensor x = torch::randn({5, 8}), w = torch::randn({3, 8}),
                            b = torch::randn({3});
        EXPECT_TRUE(torch::allclose(ls::nn::dense(x, w, b), torch::nn::functional::linear(x, w, b),
                                    1e-5, 1e-5));
        // One row, twice: the result never aliases (and so never changes) the bias.
        const torch::Tensor row = torch::randn({1, 8}), bias = b.clone();
        ls::nn::dense(row, w, b);
        EXPECT_TRUE(torch::equal(b, bias));
        EXPECT_TRUE(torch::allclose(ls::nn::dense(row, w, b),
                                    torch::nn::functional::linear(row, w, b), 1e-5, 1e-5));
    }
    const torch::Tensor xd = torch::randn({2, 4}, torch::kDouble),
                        wd = torch::randn({3, 4}, torch::kDouble);
    EXPECT_TRUE(torch::equal(ls::nn::dense(xd, wd), torch::nn::functional::linear(xd, wd)));
    // An empty batch gives an empty result.
    EXPECT_EQ(ls::nn::dense(torch::randn({0, 8}), torch::randn({3, 8})).sizes(),
              (std::vector<int64_t>{0, 3}));
}

TEST(Modules, AttentionWithoutGradientsMatchesTheAutogradPath) {
    torch::manual_seed(5);
    ls::nn::Attention attention(40, 4);
    const torch::Tensor query = torch::randn({3, 7, 40}), context = torch::randn({3, 9, 40});
    torch::Tensor mask = torch::zeros({3, 9}, torch::kBool);
    mask[1][0] = true;
    mask[2][8] = true;
    for (const bool masked : {false, true}) {
        const torch::Tensor keyMask = masked ? mask : torch::Tensor();
        const torch::Tensor withGradients =
            attention(query, context, keyMask);  // weights need grads
        ASSERT_TRUE(withGradients.requires_grad());
        torch::Tensor inPlace;
        {
            c10::InferenceMode inference;
            inPlace = attention(query, context, keyMask);
        }
        ASSERT_EQ(inPlace.sizes(), withGradients.sizes());
        EXPECT_TRUE(torch::allclose(inPlace, withGradients.detach(), 1e-5, 1e-5));
    }
}

// The inference runner of a transformer stack against the module, for the studio and reference
// decoder shapes (and an FFN wider than the width); each sequence of a batch gives the same bits
// as run alone; the VQ decoder through it matches the decoder's own forward.
TEST(Modules, TransformerRunnerMatchesTheModule) {
    torch::manual_seed(11);
    struct Shape {
        int64_t layers, dim, heads, ffn, frames;
    };
    for (const Shape& s :
         {Shape{2, 128, 4, 256, 32}, Shape{12, 256, 8, 384, 32}, Shape{1, 40, 5, 120, 7}}) {
        ls::nn::Transformer transformer(s.layers, s.dim, s.heads, s.ffn);
        transformer->eval();
        const ls::nn::TransformerRunner runner(*transformer);
        // More sequences than the runner's group of 8, so the second group is covered too.
        const torch::Tensor x = torch::randn({10, s.frames, s.dim}), before = x.clone();
        torch::Tensor expected, got, alone1, alone9, oneThread9;
        {
            c10::InferenceMode inference;
            expected = transformer(x);
            got = runner.forward(x);
            alone1 = runner.forward(x.narrow(0, 1, 1));
            alone9 = runner.forward(x.narrow(0, 9, 1));
            ls::nn::SingleThreaded single;  // as generation runs it
            oneThread9 = runner.forward(x.narrow(0, 8, 2))[1];
        }
        ASSERT_EQ(got.sizes(), expected.sizes());
        EXPECT_LT((got - expected).abs().max().item<double>(), 1e-4) << s.layers << " layers";
        EXPECT_TRUE(torch::equal(alone1[0], got[1])) << s.layers << " layers";
        EXPECT_TRUE(torch::equal(alone9[0], got[9])) << s.layers << " layers";
        EXPECT_LT((oneThread9 - got[9]).abs().max().item<double>(), 1e-5) << s.layers << " layers";
        EXPECT_TRUE(torch::equal(x, before)) << "the input is left alone";
    }
    for (const ModelConfig& c : {ModelConfig::studio(), ModelConfig::reference()}) {
        ls::nn::VqVae vq(c.vq);
        vq->eval();
        const ls::nn::VqDecoderRunners runner = vq->makeDecoderRunners();
        const torch::Tensor idx = torch::randint(c.vq.codebookSize, {2, 4}, torch::kLong);
        c10::InferenceMode inference;
        const torch::Tensor expected = vq->decodeIndices(idx),
                            got = vq->decodeIndices(idx, &runner);
        ASSERT_EQ(got.sizes(), expected.sizes());
        EXPECT_LT((got - expected).abs().max().item<double>(), 1e-4) << c.name;
        EXPECT_TRUE(torch::equal(vq->decodeIndices(idx.narrow(0, 1, 1), &runner)[0], got[1]))
            << c.name << ": a span decodes to the same bits alone and in a batch";
        ls::nn::SingleThreaded single;  // as generation decodes
        const torch::Tensor pair = vq->decodeIndices(idx, &runner);
        EXPECT_TRUE(torch::equal(vq->decodeIndices(idx.narrow(0, 1, 1), &runner)[0], pair[1]))
            << c.name << ": the same on one thread";
    }
}

TEST(Modules, VelocityTermWeighsFrameToFrameErrorsOnly) {
    torch::manual_seed(3);
    const torch::Tensor target = torch::randn({2, 32, 56});
    nn::VqOutput out;
    out.quantLoss = torch::zeros({});
    VqVaeConfig plain;
    plain.l2Weight = 1.0;
    VqVaeConfig withVelocity = plain;
    withVelocity.velocityWeight = 3.0;
    // A constant offset has no velocity error: both losses agree.
    out.reconstruction = target + 0.5;
    EXPECT_NEAR(nn::vqTrainingLoss(withVelocity, out, target, {}).item<double>(),
                nn::vqTrainingLoss(plain, out, target, {}).item<double>(), 1e-6);
    // A jittered reconstruction: the velocity term adds 3 x the loss of its frame differences.
    out.reconstruction = target + 0.1 * torch::randn({2, 32, 56});
    const auto diff = [](const torch::Tensor& x) {
        return x.narrow(1, 1, 31) - x.narrow(1, 0, 31);
    };
    const double expected = nn::vqTrainingLoss(plain, out, target, {}).item<double>() +
                            3.0 * (nn::motionL1Loss(diff(out.reconstruction), diff(target)) +
                                   nn::motionL2Loss(diff(out.reconstruction), diff(target)))
                                      .item<double>();
    EXPECT_NEAR(nn::vqTrainingLoss(withVelocity, out, target, {}).item<double>(), expected, 1e-5);
}

TEST(Modules, GroupWeightsScaleTheirColumnsOnly) {
    Eigen::VectorXf std = Eigen::VectorXf::Ones(56);
    std[1] = 3.0f;  // a column that moves more than the rest of its group
    VqVaeConfig c;
    EXPECT_FALSE(nn::vqLossWeights(c, std).defined()) << "all ones: no weights";
    c.rawScaleLoss = true;
    c.expressionWeight = 3.0;
    c.rotationWeight = 6.0;
    const torch::Tensor w = nn::vqLossWeights(c, std);
    const torch::Tensor raw = nn::rawScaleWeights(std);
    ASSERT_TRUE(w.defined());
    EXPECT_TRUE(torch::allclose(w.slice(0, 0, 50), 3.0 * raw.slice(0, 0, 50)));
    EXPECT_TRUE(torch::allclose(w.slice(0, 50, 53), 6.0 * raw.slice(0, 50, 53)));
    EXPECT_TRUE(torch::allclose(w.slice(0, 53, 56), raw.slice(0, 53, 56))) << "the jaw as before";
    EXPECT_GT(w[1].item<float>(), w[0].item<float>());
}
