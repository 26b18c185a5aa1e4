#include "core/model/modelconfig.h"

#include <cmath>

#include <filesystem>

namespace ls {

namespace {

// Overlays `patch` on `base`, refusing keys that `base` lacks and values of another type.
Status mergeChecked(Json& base, const Json& patch, const std::string& where) {
    if (!patch.is_object())
        return makeError(ErrorCode::Format,
                         where + ": expected an object, found " + jsonTypeName(patch));
    for (auto it = patch.begin(); it != patch.end(); ++it) {
        const std::string at = where + "." + it.key();
        auto target = base.find(it.key());
        if (target == base.end())
            return makeError(ErrorCode::InvalidArgument, at + ": unknown key");
        if (target->is_object()) {
            LS_TRY(mergeChecked(*target, *it, at));
            continue;
        }
        const bool sameKind = (target->is_number() && it->is_number()) ||
                              (target->is_string() && it->is_string()) ||
                              (target->is_boolean() && it->is_boolean());
        if (!sameKind)
            return makeError(ErrorCode::Value, at + ": expected " + jsonTypeName(*target) +
                                                   ", found " + jsonTypeName(*it));
        if (target->is_number_integer() && !it->is_number_integer())
            return makeError(ErrorCode::Value, at + ": expected an integer, found " + it->dump());
        *target = *it;
    }
    return {};
}

Status positive(int v, const std::string& what) {
    if (v > 0)
        return {};
    return makeError(ErrorCode::Value,
                     what + ": expected a positive integer, found " + std::to_string(v));
}

// A size: positive and at most `max` (a config, or a bundle's stored config, must not ask for
// absurd allocations).
Status sized(int v, int max, const std::string& what) {
    if (v > 0 && v <= max)
        return {};
    return makeError(ErrorCode::Value, what + ": expected an integer in [1, " +
                                           std::to_string(max) + "], found " + std::to_string(v));
}

Status divisible(int a, int b, const std::string& what) {
    if (b > 0 && a % b == 0)
        return {};
    return makeError(ErrorCode::Value,
                     what + ": " + std::to_string(a) + " is not divisible by " + std::to_string(b));
}

}  // namespace

const char* speakerInputName(SpeakerInput input) {
    switch (input) {
        case SpeakerInput::Audio:
            return "audio";
        case SpeakerInput::Motion:
            return "motion";
        case SpeakerInput::Concat:
            return "concat";
        case SpeakerInput::CrossAttention:
            return "cross_attention";
    }
    return "?";
}

Result<SpeakerInput> parseSpeakerInput(const std::string& name, const std::string& where) {
    for (SpeakerInput s : {SpeakerInput::Audio, SpeakerInput::Motion, SpeakerInput::Concat,
                           SpeakerInput::CrossAttention})
        if (name == speakerInputName(s))
            return s;
    return makeError(
        ErrorCode::Value,
        where + ": expected audio, motion, concat or cross_attention, found '" + name + "'");
}

const char* clipEdgesName(ClipEdges edges) {
    return edges == ClipEdges::Held ? "held" : "mean";
}

Result<ClipEdges> parseClipEdges(const std::string& name, const std::string& where) {
    for (ClipEdges e : {ClipEdges::Held, ClipEdges::Mean})
        if (name == clipEdgesName(e))
            return e;
    return makeError(ErrorCode::Value,
                     where + ": expected \"held\" or \"mean\", found \"" + name + "\"");
}

int VqVaeConfig::tokensPerSpan() const {
    return spanFrames / kWindowFrames;
}

int PredictorConfig::speakerFrames() const {
    return (pastTokens + 1) * kWindowFrames;
}

ModelConfig ModelConfig::reference() {
    return ModelConfig{};
}

ModelConfig ModelConfig::studio() {
    ModelConfig c;
    c.name = "studio";
    c.vq.hidden = 128;
    c.vq.layers = 2;
    c.vq.heads = 4;
    c.vq.ffn = 256;
    c.vq.codebookSize = 128;
    c.vq.codeDim = 64;
    c.vq.restartEvery = 50;
    c.vq.rawScaleLoss = true;
    c.vq.l2Weight = 1.0;  // keeps smiles, blinks and brow raises (docs/model.md)
    c.predictor.speakerHidden = 128;
    c.predictor.speakerLayers = 2;
    c.predictor.speakerHeads = 4;
    c.predictor.speakerFfn = 256;
    c.predictor.fusionHidden = 128;
    c.predictor.fusionLayers = 3;
    c.predictor.fusionHeads = 4;
    c.predictor.fusionFfn = 256;
    c.predictor.dropout = 0.1;
    c.train.vqSteps = 6000;
    c.train.predictorSteps = 4000;
    c.train.vqPeakLr = 5e-4;
    c.train.vqWarmupSteps = 300;
    c.train.predictorPeakLr = 5e-4;
    c.train.predictorWarmupSteps = 300;
    c.train.validateEvery = 250;
    c.train.checkpointEvery = 500;
    return c;
}

Result<ModelConfig> ModelConfig::load(const std::string& nameOrPath) {
    if (nameOrPath == "reference")
        return reference();
    if (nameOrPath == "studio")
        return studio();
    if (!std::filesystem::exists(nameOrPath))
        return makeError(
            ErrorCode::NotFound,
            nameOrPath + ": no such config (expected 'studio', 'reference' or a JSON file)");
    LS_ASSIGN_OR_RETURN(Json doc, readJsonFile(nameOrPath));
    return fromJson(doc, nameOrPath);
}

Json ModelConfig::architectureJson() const {
    Json j = toJson();
    j.erase("train");
    j.erase("sampling");
    j.erase("name");
    return j;
}

Json ModelConfig::faceSamplingJson() const {
    if (vq.faceCodes <= 0)
        return Json();
    return Json{{"face_temperature_scale", faceTemperatureScale},
                {"face_guidance_scale", faceGuidanceScale}};
}

Json ModelConfig::toJson() const {
    return Json{
        {"name", name},
        {"vq",
         {{"hidden", vq.hidden},
          {"layers", vq.layers},
          {"heads", vq.heads},
          {"ffn", vq.ffn},
          {"codebook_size", vq.codebookSize},
          {"code_dim", vq.codeDim},
          {"span_frames", vq.spanFrames},
          {"commitment", vq.commitment},
          {"restart_every", vq.restartEvery},
          {"raw_scale_loss", vq.rawScaleLoss},
          {"l2_weight", vq.l2Weight},
          {"velocity_weight", vq.velocityWeight},
          {"rotation_weight", vq.rotationWeight},
          {"expression_weight", vq.expressionWeight},
          {"face_codes", vq.faceCodes}}},
        {"predictor",
         {{"speaker_input", speakerInputName(predictor.speakerInput)},
          {"no_vq", predictor.noVq},
          {"past_tokens", predictor.pastTokens},
          {"speaker_hidden", predictor.speakerHidden},
          {"speaker_layers", predictor.speakerLayers},
          {"speaker_heads", predictor.speakerHeads},
          {"speaker_ffn", predictor.speakerFfn},
          {"fusion_hidden", predictor.fusionHidden},
          {"fusion_layers", predictor.fusionLayers},
          {"fusion_heads", predictor.fusionHeads},
          {"fusion_ffn", predictor.fusionFfn},
          {"dropout", predictor.dropout},
          {"speaker_dropout", predictor.speakerDropout},
          {"speaker_motion_dropout", predictor.speakerMotionDropout}}},
        {"train",
         {{"batch_size", train.batchSize},
          {"vq_steps", train.vqSteps},
          {"predictor_steps", train.predictorSteps},
          {"vq_peak_lr", train.vqPeakLr},
          {"vq_warmup_steps", train.vqWarmupSteps},
          {"predictor_peak_lr", train.predictorPeakLr},
          {"predictor_warmup_steps", train.predictorWarmupSteps},
          {"validation_fraction", train.validationFraction},
          {"validate_every", train.validateEvery},
          {"checkpoint_every", train.checkpointEvery},
          {"threads", train.threads},
          {"seed", train.seed}}},
        {"sampling",
         {{"temperature", sampling.temperature},
          {"top_p", sampling.topP},
          {"guidance", sampling.guidance},
          {"clip_edges", clipEdgesName(clipEdges)},
          {"face_temperature_scale", faceTemperatureScale},
          {"face_guidance_scale", faceGuidanceScale}}},
        {"audio_features", audio.toJson()},
    };
}

Result<ModelConfig> ModelConfig::fromJson(const Json& json, const std::string& where) {
    if (!json.is_object())
        return makeError(ErrorCode::Format,
                         where + ": expected a config object, found " + jsonTypeName(json));
    std::string baseName = "studio";
    if (auto b = json.find("base"); b != json.end()) {
        if (!b->is_string() || (*b != "studio" && *b != "reference"))
            return makeError(ErrorCode::Value,
                             where + ".base: expected \"studio\" or \"reference\"");
        baseName = b->get<std::string>();
    }
    const ModelConfig base = baseName == "studio" ? studio() : reference();
    Json merged = base.toJson();
    Json patch = json;
    patch.erase("base");
    LS_TRY(mergeChecked(merged, patch, where));

    ModelConfig c;
    c.name = merged["name"].get<std::string>();
    const Json& v = merged["vq"];
    c.vq.hidden = v["hidden"];
    c.vq.layers = v["layers"];
    c.vq.heads = v["heads"];
    c.vq.ffn = v["ffn"];
    c.vq.codebookSize = v["codebook_size"];
    c.vq.codeDim = v["code_dim"];
    c.vq.spanFrames = v["span_frames"];
    c.vq.commitment = v["commitment"];
    c.vq.restartEvery = v["restart_every"];
    c.vq.rawScaleLoss = v["raw_scale_loss"];
    c.vq.l2Weight = v["l2_weight"];
    c.vq.velocityWeight = v["velocity_weight"];
    c.vq.rotationWeight = v["rotation_weight"];
    c.vq.expressionWeight = v["expression_weight"];
    c.vq.faceCodes = v["face_codes"];
    const Json& p = merged["predictor"];
    LS_ASSIGN_OR_RETURN(c.predictor.speakerInput,
                        parseSpeakerInput(p["speaker_input"].get<std::string>(),
                                          where + ".predictor.speaker_input"));
    c.predictor.noVq = p["no_vq"];
    c.predictor.pastTokens = p["past_tokens"];
    c.predictor.speakerHidden = p["speaker_hidden"];
    c.predictor.speakerLayers = p["speaker_layers"];
    c.predictor.speakerHeads = p["speaker_heads"];
    c.predictor.speakerFfn = p["speaker_ffn"];
    c.predictor.fusionHidden = p["fusion_hidden"];
    c.predictor.fusionLayers = p["fusion_layers"];
    c.predictor.fusionHeads = p["fusion_heads"];
    c.predictor.fusionFfn = p["fusion_ffn"];
    c.predictor.dropout = p["dropout"];
    c.predictor.speakerDropout = p["speaker_dropout"];
    c.predictor.speakerMotionDropout = p["speaker_motion_dropout"];
    const Json& t = merged["train"];
    c.train.batchSize = t["batch_size"];
    c.train.vqSteps = t["vq_steps"];
    c.train.predictorSteps = t["predictor_steps"];
    c.train.vqPeakLr = t["vq_peak_lr"];
    c.train.vqWarmupSteps = t["vq_warmup_steps"];
    c.train.predictorPeakLr = t["predictor_peak_lr"];
    c.train.predictorWarmupSteps = t["predictor_warmup_steps"];
    c.train.validationFraction = t["validation_fraction"];
    c.train.validateEvery = t["validate_every"];
    c.train.checkpointEvery = t["checkpoint_every"];
    c.train.threads = t["threads"];
    c.train.seed = t["seed"];
    c.sampling.temperature = merged["sampling"]["temperature"];
    c.sampling.topP = merged["sampling"]["top_p"];
    c.sampling.guidance = merged["sampling"]["guidance"];
    LS_ASSIGN_OR_RETURN(c.clipEdges,
                        parseClipEdges(merged["sampling"]["clip_edges"].get<std::string>(),
                                       where + ".sampling.clip_edges"));
    c.faceTemperatureScale = merged["sampling"]["face_temperature_scale"];
    c.faceGuidanceScale = merged["sampling"]["face_guidance_scale"];
    LS_ASSIGN_OR_RETURN(c.audio,
                        MelConfig::fromJson(merged["audio_features"], where + ".audio_features"));
    LS_TRY(c.validate(where));
    return c;
}

Status ModelConfig::checkGuidance(double g, const std::string& where) const {
    if (g == 1.0 || predictor.hasNullSpeaker())
        return {};
    return makeError(ErrorCode::InvalidArgument,
                     where + ": guidance " + std::to_string(g) +
                         " needs a token predictor trained with predictor.speaker_dropout > 0 "
                         "(config '" +
                         name + "' has none); use 1");
}

int64_t ModelConfig::approximateParameters() const {
    // Attention (4 h^2) and feed-forward (2 h f) weights per transformer layer; the speaker
    // encoder's cross-attention layers count twice.
    auto layer = [](int64_t h, int64_t f) { return 4 * h * h + 2 * h * f; };
    const int64_t vqParams =
        vq.faceCodes > 0 ? 4 * int64_t(vq.layers) * layer(vq.hidden, vq.ffn) +
                               int64_t(vq.codebookSize / vq.faceCodes + vq.faceCodes) * vq.codeDim
                         : 2 * int64_t(vq.layers) * layer(vq.hidden, vq.ffn) +
                               int64_t(vq.codebookSize) * vq.codeDim;
    const int64_t speaker =
        2 * int64_t(predictor.speakerLayers) * layer(predictor.speakerHidden, predictor.speakerFfn);
    const int64_t fusion =
        int64_t(predictor.fusionLayers) * layer(predictor.fusionHidden, predictor.fusionFfn);
    return vqParams + speaker + fusion;
}

Status ModelConfig::validate(const std::string& where) const {
    LS_TRY(sized(vq.hidden, 4096, where + ".vq.hidden"));
    LS_TRY(sized(vq.layers, 64, where + ".vq.layers"));
    LS_TRY(sized(vq.heads, 64, where + ".vq.heads"));
    LS_TRY(divisible(vq.hidden, vq.heads, where + ".vq.hidden/heads"));
    LS_TRY(sized(vq.ffn, 16384, where + ".vq.ffn"));
    LS_TRY(sized(vq.codebookSize, 65536, where + ".vq.codebook_size"));
    LS_TRY(sized(vq.codeDim, 4096, where + ".vq.code_dim"));
    LS_TRY(sized(vq.spanFrames, 4096, where + ".vq.span_frames"));
    LS_TRY(divisible(vq.spanFrames, kWindowFrames, where + ".vq.span_frames"));
    LS_TRY(sized(predictor.pastTokens, 256, where + ".predictor.past_tokens"));
    LS_TRY(sized(predictor.speakerHidden, 4096, where + ".predictor.speaker_hidden"));
    LS_TRY(sized(predictor.speakerLayers, 64, where + ".predictor.speaker_layers"));
    LS_TRY(divisible(predictor.speakerHidden, predictor.speakerHeads,
                     where + ".predictor.speaker_hidden/heads"));
    LS_TRY(sized(predictor.speakerFfn, 16384, where + ".predictor.speaker_ffn"));
    LS_TRY(sized(predictor.fusionHidden, 4096, where + ".predictor.fusion_hidden"));
    LS_TRY(sized(predictor.fusionLayers, 64, where + ".predictor.fusion_layers"));
    LS_TRY(divisible(predictor.fusionHidden, predictor.fusionHeads,
                     where + ".predictor.fusion_hidden/heads"));
    if (const int64_t n = approximateParameters(); n > kMaxParameters)
        return makeError(ErrorCode::Value,
                         where + ": the sizes describe a model of about " +
                             std::to_string(n / 1000000) + " M parameters (at most " +
                             std::to_string(kMaxParameters / 1000000) + " M are allowed)");
    LS_TRY(sized(predictor.fusionFfn, 16384, where + ".predictor.fusion_ffn"));
    if (!(predictor.dropout >= 0 && predictor.dropout < 1))
        return makeError(ErrorCode::Value,
                         where + ".predictor.dropout: expected a value in [0, 1)");
    if (!(predictor.speakerDropout >= 0 && predictor.speakerDropout < 1))
        return makeError(ErrorCode::Value,
                         where + ".predictor.speaker_dropout: expected a value in [0, 1)");
    if (!(predictor.speakerMotionDropout >= 0 && predictor.speakerMotionDropout < 1))
        return makeError(ErrorCode::Value,
                         where + ".predictor.speaker_motion_dropout: expected a value in [0, 1)");
    if (predictor.speakerMotionDropout > 0 && predictor.speakerInput == SpeakerInput::Audio)
        return makeError(ErrorCode::Value,
                         where +
                             ".predictor.speaker_motion_dropout: the audio-only speaker input has "
                             "no motion to drop");
    if (vq.restartEvery < 0)
        return makeError(ErrorCode::Value, where + ".vq.restart_every: expected >= 0");
    if (!(vq.l2Weight >= 0) || !std::isfinite(vq.l2Weight))
        return makeError(ErrorCode::Value, where + ".vq.l2_weight: expected a finite value >= 0");
    if (!(vq.velocityWeight >= 0) || !std::isfinite(vq.velocityWeight))
        return makeError(ErrorCode::Value,
                         where + ".vq.velocity_weight: expected a finite value >= 0");
    if (!(vq.rotationWeight > 0) || !std::isfinite(vq.rotationWeight))
        return makeError(ErrorCode::Value,
                         where + ".vq.rotation_weight: expected a finite value > 0");
    if (!(vq.expressionWeight > 0) || !std::isfinite(vq.expressionWeight))
        return makeError(ErrorCode::Value,
                         where + ".vq.expression_weight: expected a finite value > 0");
    if (!(faceTemperatureScale > 0) || !std::isfinite(faceTemperatureScale))
        return makeError(ErrorCode::Value,
                         where + ".sampling.face_temperature_scale: expected a finite value > 0");
    if (!(faceGuidanceScale >= 0 && faceGuidanceScale <= 4))
        return makeError(ErrorCode::Value,
                         where + ".sampling.face_guidance_scale: expected a value in [0, 4]");
    if (vq.faceCodes > 0 && predictor.noVq)
        return makeError(ErrorCode::Value, where +
                                               ".vq.face_codes: a NoVQ model has no codes "
                                               "to factor; use 0");
    if (vq.faceCodes < 0 || vq.faceCodes == 1 ||
        (vq.faceCodes > 1 &&
         (vq.codebookSize % vq.faceCodes != 0 || vq.codebookSize / vq.faceCodes < 2)))
        return makeError(ErrorCode::Value,
                         where +
                             ".vq.face_codes: expected 0 (one codebook) or a divisor of "
                             "codebook_size (" +
                             std::to_string(vq.codebookSize) +
                             ") from 2 to codebook_size / 2, found " +
                             std::to_string(vq.faceCodes));
    LS_TRY(sized(train.batchSize, 4096, where + ".train.batch_size"));
    LS_TRY(positive(train.validateEvery, where + ".train.validate_every"));
    LS_TRY(positive(train.checkpointEvery, where + ".train.checkpoint_every"));
    LS_TRY(sized(train.threads, 256, where + ".train.threads"));
    if (train.vqSteps < 0 || train.predictorSteps < 0)
        return makeError(ErrorCode::Value, where + ".train: step counts must be >= 0");
    if (!(train.vqPeakLr > 0) || !(train.predictorPeakLr > 0))
        return makeError(ErrorCode::Value, where + ".train: learning rates must be > 0");
    if (!(train.validationFraction > 0 && train.validationFraction < 1))
        return makeError(ErrorCode::Value,
                         where + ".train.validation_fraction: expected a value in (0, 1)");
    if (!(sampling.temperature > 0))
        return makeError(ErrorCode::Value, where + ".sampling.temperature: expected > 0");
    if (!(sampling.topP > 0 && sampling.topP <= 1))
        return makeError(ErrorCode::Value, where + ".sampling.top_p: expected a value in (0, 1]");
    if (!(sampling.guidance >= 0 && sampling.guidance <= 10))
        return makeError(ErrorCode::Value,
                         where + ".sampling.guidance: expected a value in [0, 10]");
    LS_TRY(checkGuidance(sampling.guidance, where + ".sampling.guidance"));
    if (audio.nMels != 128 || audio.framesPerMotionFrame != 4)
        return makeError(
            ErrorCode::Value,
            where + ".audio_features: the model expects 128 mels at 4 frames per motion frame");
    return audio.validate(where + ".audio_features");
}

}  // namespace ls
