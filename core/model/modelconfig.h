#pragma once

#include <algorithm>
#include <cstdint>
#include <string>

#include "core/audio/melspectrogram.h"
#include "core/base/json.h"
#include "core/base/result.h"
#include "core/types/tokentrack.h"

namespace ls {

// Which speaker signals the predictor sees (the paper's Table 2 ablations).
enum class SpeakerInput {
    Audio,           // audio only (the studio uses this for clips without a speaker motion track)
    Motion,          // speaker motion only
    Concat,          // audio and motion features concatenated, then self-attention
    CrossAttention,  // audio queries attend over motion keys/values (the paper's model; default)
};

const char* speakerInputName(SpeakerInput input);
Result<SpeakerInput> parseSpeakerInput(const std::string& name, const std::string& where);

// Motion VQ-VAE. A span of `spanFrames` frames is encoded into spanFrames / kWindowFrames tokens,
// one per 8-frame window (three halvings: a stride-2 conv and two max-pools).
struct VqVaeConfig {
    int hidden = 256;  // conv channels and transformer width
    int layers = 12;   // transformer layers in each of encoder and decoder
    int heads = 8;
    int ffn = 384;
    int codebookSize = 200;  // K
    int codeDim = 256;       // d_z
    int spanFrames = 32;
    double commitment = 0.25;
    // Our fix for codebook collapse (off in the reference config): every `restartEvery` steps,
    // codes unused since the last check move onto random encoder outputs of the current batch.
    int restartEvery = 0;
    // Weigh the reconstruction error of each column by its std (raw units; off in the reference,
    // which weighs every normalised column alike). With it, near-constant columns that
    // normalisation blows up to unit variance no longer dominate what the codes spend capacity on.
    bool rawScaleLoss = false;
    // Weight of a squared-error term added to the L1 reconstruction loss (0: L1 only, as the
    // reference). L1's optimum is the median, which for sparse events (a smile, a blink: zero
    // most of the time) is "no event"; the squared error's is the mean, which keeps them.
    double l2Weight = 0.0;
    // Weight of the same reconstruction loss (L1, plus l2Weight x squared) on the frame-to-frame
    // differences (0: off, as the reference): it rewards the shape of fast, sparse movements
    // such as nods.
    double velocityWeight = 0.0;
    // Factor on the rotation group's column weights in the reconstruction loss (1: the groups
    // count alike, as the reference). A nod is a few hundredths of a radian on top of the head's
    // slow pose: next to a blink or a smile it is cheap to drop, and the shipped studio codebook
    // keeps a fifth of it (docs/model.md, "Open: a codebook that keeps nods").
    double rotationWeight = 1.0;
    // Factor on the expression group's column weights, as rotationWeight for the rotation (1: as
    // before). The expression group's error is a mean over 50 columns, so a blink or a smile,
    // one column each, counts for 1/50 of it; with rotation_weight 6 the shipped codes have no
    // room left for blinks (docs/model.md, "Open: a codebook that keeps blinks").
    double expressionWeight = 1.0;
    // Codes of the face's codebook (0: one codebook over whole windows, as the reference). With
    // K = codebookSize and F = faceCodes, a factored VQ-VAE has a head codebook of K / F codes
    // (head rotation) and a face codebook of F codes (expression and jaw), each with its own
    // encoder and decoder, so blinks and smiles no longer compete with nods for the same codes;
    // a window's code is head * F + face (docs/model.md, "Factored codes").
    int faceCodes = 0;

    int tokensPerSpan() const;
};

// Speaker encoder + autoregressive predictor over codebook indices.
struct PredictorConfig {
    SpeakerInput speakerInput = SpeakerInput::CrossAttention;
    // NoVQ ablation: regress the next window's continuous motion instead of a code index.
    bool noVq = false;
    int pastTokens = 4;  // listener windows of context (tau)
    int speakerHidden = 400;
    int speakerLayers = 2;  // cross-modal (or self-attention) layers
    int speakerHeads = 10;
    int speakerFfn = 128;
    int fusionHidden = 200;
    int fusionLayers = 5;
    int fusionHeads = 10;
    int fusionFfn = 128;
    // Dropout in the predictor's transformers during training (0 in the reference; ours
    // regularises the small studio model on a small corpus).
    double dropout = 0.0;
    // Classifier-free guidance (docs/model.md, "Guidance"): the share of training examples whose
    // speaker encoding is replaced by the null speaker (zeros), so that the same predictor also
    // learns p(token | past tokens) without the speaker. 0: never (no guidance at sampling).
    double speakerDropout = 0.0;
    // The share of training examples whose speaker motion alone is replaced by the mean motion
    // (zeros after normalisation) while their audio stays, so that the encoder learns to time
    // responses from the speech too (0: never, as the reference). For speaker inputs with motion.
    double speakerMotionDropout = 0.0;

    // Whether the predictor has a null-speaker distribution to guide against (a token predictor
    // trained with speakerDropout > 0): what any guidance other than 1 needs.
    bool hasNullSpeaker() const { return speakerDropout > 0 && !noVq; }

    // Speaker context of one prediction: the past windows and one window of lookahead.
    int speakerFrames() const;
};

struct TrainConfig {
    int batchSize = 32;
    int vqSteps = 4000;
    int predictorSteps = 4000;
    // Noam schedule: lr rises linearly to the peak at `warmupSteps`, then decays as 1/sqrt(step).
    double vqPeakLr = 3.95e-4;
    int vqWarmupSteps = 100000;
    double predictorPeakLr = 2.24e-6;
    int predictorWarmupSteps = 100000;
    double validationFraction = 0.3;
    int validateEvery = 200;
    int checkpointEvery = 1000;
    int threads = 2;
    uint64_t seed = 1;
};

// Sampling defaults stored with the model (its config's "sampling" section); the studio can
// override them per range.
using SamplingConfig = SamplingParams;

// What the predictor sees beyond a clip's edges, where its context reaches before the first
// frame (and the speaker's one window of lookahead after the last): config
// "sampling.clip_edges", docs/model.md, "Clip edges".
// - Held (default, "held"): the listener before the clip is at rest (the VQ-VAE's code for a
//   still listener at the training mean, as the reference's rollout, which zeroes the listener
//   before the frames it predicts) and the speaker holds the clip's first frame (after the
//   clip, its last).
// - Mean ("mean", sessions 1-22): no listener past (masked) and the speaker's training mean,
//   which reads as speech that stops at the clip start: the listener nodded in its first second.
enum class ClipEdges { Held, Mean };

const char* clipEdgesName(ClipEdges edges);  // "held", "mean"
Result<ClipEdges> parseClipEdges(const std::string& name, const std::string& where);

struct ModelConfig {
    std::string name = "reference";
    VqVaeConfig vq;
    PredictorConfig predictor;
    TrainConfig train;
    SamplingConfig sampling;
    ClipEdges clipEdges = ClipEdges::Held;
    // Factored codes (vq.faceCodes > 0): the face codes are drawn at this times a window's
    // temperature, the head codes at the temperature itself (1: one temperature, as a single
    // codebook). A blink is an idle event the speaker does not predict: a temperature below 1
    // thins it out, and the listener stops blinking (docs/model.md, "Factored codes").
    double faceTemperatureScale = 1.0;
    // Factored codes: the share s of guidance's push that the face codes get. A window guided at
    // g draws its head codes at g and its face codes at 1 + s (g - 1) (faceGuidance): 0 draws
    // the face from the predictor's speaker-conditioned distribution unguided, 1 (the default)
    // guides both alike (exactly g); never below 0. Guidance boosts a response at every window
    // where it is plausible, so the first boosted window comes early: a smile drawn unguided
    // follows the learned timing.
    double faceGuidanceScale = 1.0;
    double faceGuidance(double g) const {
        return faceGuidanceScale == 1.0 ? g : std::max(0.0, 1.0 + faceGuidanceScale * (g - 1.0));
    }
    MelConfig audio;

    // Whether sampling at guidance scale `g` is possible: g == 1, or a predictor trained with
    // the null speaker. Otherwise an error naming `where` and the fix.
    Status checkGuidance(double g, const std::string& where) const;

    // The authors' hyperparameters exactly (REFERENCE.md).
    static ModelConfig reference();
    // Small enough to train on 2 CPU cores in tens of minutes (docs/model.md).
    static ModelConfig studio();
    // "reference", "studio", or a JSON file.
    static Result<ModelConfig> load(const std::string& nameOrPath);

    Json toJson() const;
    // Factored codes' face sampling as provenance records it ({"face_temperature_scale",
    // "face_guidance_scale"}); null for a single codebook.
    Json faceSamplingJson() const;
    // Missing keys keep the defaults of the named base config ("base": "studio"|"reference");
    // unknown keys and bad values are errors naming the key.
    static Result<ModelConfig> fromJson(const Json& json, const std::string& where);
    // Ranges, divisibility and a size limit (kMaxParameters) so that no config, nor a bundle's
    // stored one, asks for an absurd model.
    Status validate(const std::string& where) const;
    // The transformer weights the sizes describe (an estimate within a few percent).
    int64_t approximateParameters() const;
    static constexpr int64_t kMaxParameters = 200'000'000;
    // The architecture part only (what must match between a bundle and its config).
    Json architectureJson() const;
};

}  // namespace ls
