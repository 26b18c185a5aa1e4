#include "core/synth/synthconfig.h"

#include <cmath>
#include <set>
#include <vector>

#include "core/motion/l2ldataset.h"

namespace ls {

namespace {

// One JSON-visible parameter. A single table drives toJson, fromJson and the range checks,
// so a parameter can never be written without also being readable and checked.
struct Field {
    enum Kind { Int, Double, Bool };
    const char* section;  // "" for top-level keys
    const char* key;
    Kind kind;
    void* ptr;
    double lo, hi;
};

std::vector<Field> fieldTable(SynthConfig& c) {
    SpeechParams& s = c.speech;
    VoiceParams& v = c.voice;
    SpeakerMotionParams& m = c.speakerMotion;
    ListenerStyle& l = c.listener;
    return {
        {"", "train_conversations", Field::Int, &c.trainConversations, 0, 100000},
        {"", "test_conversations", Field::Int, &c.testConversations, 0, 100000},
        {"", "conversation_seconds", Field::Double, &c.conversationSeconds, 1, 36000},
        {"", "fps", Field::Double, &c.fps, 1, 240},
        {"", "sample_rate", Field::Int, &c.sampleRate, 8000, 192000},
        {"", "window_frames", Field::Int, &c.windowFrames, 8, 100000},
        {"", "window_stride", Field::Int, &c.windowStride, 1, 100000},
        {"", "smooth_motion", Field::Bool, &c.smoothMotion, 0, 1},

        {"speech", "lead_in_seconds", Field::Double, &s.leadInSeconds, 0, 60},
        {"speech", "utterance_min_seconds", Field::Double, &s.utteranceMinSeconds, 0.1, 600},
        {"speech", "utterance_max_seconds", Field::Double, &s.utteranceMaxSeconds, 0.1, 600},
        {"speech", "pause_min_seconds", Field::Double, &s.pauseMinSeconds, 0.05, 600},
        {"speech", "pause_max_seconds", Field::Double, &s.pauseMaxSeconds, 0.05, 600},
        {"speech", "syllable_rate_hz", Field::Double, &s.syllableRateHz, 0.5, 20},
        {"speech", "syllable_rate_jitter", Field::Double, &s.syllableRateJitter, 0, 0.9},
        {"speech", "emphasis_probability", Field::Double, &s.emphasisProbability, 0, 1},
        {"speech", "laugh_probability", Field::Double, &s.laughProbability, 0, 1},
        {"speech", "laugh_min_seconds", Field::Double, &s.laughMinSeconds, 0.1, 60},
        {"speech", "laugh_max_seconds", Field::Double, &s.laughMaxSeconds, 0.1, 60},

        {"voice", "pitch_mean_hz", Field::Double, &v.pitchMeanHz, 50, 500},
        {"voice", "pitch_jitter_semitones", Field::Double, &v.pitchJitterSemitones, 0, 12},
        {"voice", "declination_semitones", Field::Double, &v.declinationSemitones, 0, 12},
        {"voice", "emphasis_pitch_semitones", Field::Double, &v.emphasisPitchSemitones, 0, 12},
        {"voice", "emphasis_gain", Field::Double, &v.emphasisGain, 0, 4},
        {"voice", "unvoiced_probability", Field::Double, &v.unvoicedProbability, 0, 1},
        {"voice", "amplitude", Field::Double, &v.amplitude, 0, 0.5},
        {"voice", "unvoiced_gain", Field::Double, &v.unvoicedGain, 0, 4},
        {"voice", "laugh_gain", Field::Double, &v.laughGain, 0, 4},
        {"voice", "breathiness", Field::Double, &v.breathiness, 0, 1},
        {"voice", "noise_floor", Field::Double, &v.noiseFloor, 0, 0.1},

        {"speaker_motion", "jaw_open_rad", Field::Double, &m.jawOpenRad, 0, 0.4},
        {"speaker_motion", "mouth_open_expression", Field::Double, &m.mouthOpenExpression, 0, 3},
        {"speaker_motion", "laugh_jaw_rad", Field::Double, &m.laughJawRad, 0, 0.4},
        {"speaker_motion", "laugh_smile", Field::Double, &m.laughSmile, 0, 3},
        {"speaker_motion", "emphasis_brow", Field::Double, &m.emphasisBrow, 0, 3},
        {"speaker_motion", "emphasis_nod_rad", Field::Double, &m.emphasisNodRad, 0, 0.3},
        {"speaker_motion", "talking_head_rad", Field::Double, &m.talkingHeadRad, 0, 0.3},
        {"speaker_motion", "sway_rad", Field::Double, &m.swayRad, 0, 0.3},
        {"speaker_motion", "blink_rate_hz", Field::Double, &m.blinkRateHz, 0, 3},
        {"speaker_motion", "blink_amplitude", Field::Double, &m.blinkAmplitude, 0, 3},
        {"speaker_motion", "lip_press_probability", Field::Double, &m.lipPressProbability, 0, 1},
        {"speaker_motion", "lip_press", Field::Double, &m.lipPress, 0, 3},
        {"speaker_motion", "expression_noise", Field::Double, &m.expressionNoise, 0, 1},

        {"listener", "p_nod", Field::Double, &l.pNod, 0, 1},
        {"listener", "p_alt", Field::Double, &l.pAlt, 0, 1},
        {"listener", "alt_brow_fraction", Field::Double, &l.altBrowFraction, 0, 1},
        {"listener", "p_smile", Field::Double, &l.pSmile, 0, 1},
        {"listener", "smile_hold_seconds", Field::Double, &l.smileHoldSeconds, 0, 60},
        {"listener", "lag_mean_frames", Field::Double, &l.lagMeanFrames, 0, 300},
        {"listener", "lag_jitter_frames", Field::Double, &l.lagJitterFrames, 0, 100},
        {"listener", "nod_cycles_min", Field::Int, &l.nodCyclesMin, 1, 10},
        {"listener", "nod_cycles_max", Field::Int, &l.nodCyclesMax, 1, 10},
        {"listener", "nod_freq_min_hz", Field::Double, &l.nodFreqMinHz, 0.5, 10},
        {"listener", "nod_freq_max_hz", Field::Double, &l.nodFreqMaxHz, 0.5, 10},
        {"listener", "nod_amplitude_rad", Field::Double, &l.nodAmplitudeRad, 0, 0.25},
        {"listener", "amplitude_jitter", Field::Double, &l.amplitudeJitter, 0, 0.4},
        {"listener", "brow_amplitude", Field::Double, &l.browAmplitude, 0, 3},
        {"listener", "alt_smile_amplitude", Field::Double, &l.altSmileAmplitude, 0, 3},
        {"listener", "mirror_smile_amplitude", Field::Double, &l.mirrorSmileAmplitude, 0, 3},
        {"listener", "blink_rate_hz", Field::Double, &l.blinkRateHz, 0, 3},
        {"listener", "blink_amplitude", Field::Double, &l.blinkAmplitude, 0, 3},
        {"listener", "sway_rad", Field::Double, &l.swayRad, 0, 0.3},
        {"listener", "posture_shift_rate_hz", Field::Double, &l.postureShiftRateHz, 0, 2},
        {"listener", "posture_shift_rad", Field::Double, &l.postureShiftRad, 0, 0.2},
        {"listener", "jaw_rest_rad", Field::Double, &l.jawRestRad, 0, 0.3},
        {"listener", "jaw_noise_rad", Field::Double, &l.jawNoiseRad, 0, 0.1},
        {"listener", "expression_noise", Field::Double, &l.expressionNoise, 0, 1},
    };
}

const char* const kSections[] = {"speech", "voice", "speaker_motion", "listener"};
constexpr const char* kAudioFeaturesKey = "audio_features";

std::string fieldName(const Field& f) {
    return f.section[0] ? std::string(f.section) + "." + f.key : std::string(f.key);
}

Error valueError(const std::string& where, const std::string& key, const std::string& what) {
    return makeError(ErrorCode::Value, where + ": " + key + ": " + what);
}

std::string numberText(double v) {
    return Json(v).dump();
}

Status readField(const Field& f, const Json& value, const std::string& where) {
    const std::string name = fieldName(f);
    const std::string range = "[" + numberText(f.lo) + ", " + numberText(f.hi) + "]";
    switch (f.kind) {
        case Field::Bool:
            if (!value.is_boolean())
                return valueError(where, name, "expected boolean, found " + jsonTypeName(value));
            *static_cast<bool*>(f.ptr) = value.get<bool>();
            return {};
        case Field::Int: {
            if (!value.is_number())
                return valueError(where, name, "expected integer, found " + jsonTypeName(value));
            const double d = value.get<double>();
            if (!std::isfinite(d) || d != std::floor(d))
                return valueError(where, name, "expected integer, found " + value.dump());
            if (d < f.lo || d > f.hi)
                return valueError(where, name,
                                  "expected integer in " + range + ", found " + value.dump());
            *static_cast<int*>(f.ptr) = static_cast<int>(d);
            return {};
        }
        case Field::Double: {
            if (!value.is_number())
                return valueError(where, name, "expected number, found " + jsonTypeName(value));
            const double d = value.get<double>();
            if (!std::isfinite(d) || d < f.lo || d > f.hi)
                return valueError(where, name,
                                  "expected number in " + range + ", found " + value.dump());
            *static_cast<double*>(f.ptr) = d;
            return {};
        }
    }
    return {};
}

Status checkRange(const Field& f, const std::string& where) {
    double d = 0;
    switch (f.kind) {
        case Field::Bool:
            return {};
        case Field::Int:
            d = *static_cast<const int*>(f.ptr);
            break;
        case Field::Double:
            d = *static_cast<const double*>(f.ptr);
            break;
    }
    if (!std::isfinite(d) || d < f.lo || d > f.hi) {
        return valueError(where, fieldName(f),
                          "expected value in [" + numberText(f.lo) + ", " + numberText(f.hi) +
                              "], found " + numberText(d));
    }
    return {};
}

Status checkUnknownKeys(const Json& object, const std::set<std::string>& known,
                        const std::string& where, const std::string& prefix) {
    for (auto it = object.begin(); it != object.end(); ++it) {
        if (known.count(it.key()) == 0) {
            std::string list;
            for (const std::string& k : known)
                list += (list.empty() ? "" : ", ") + k;
            return makeError(ErrorCode::InvalidArgument, where + ": unknown key '" + prefix +
                                                             it.key() + "' (known: " + list + ")");
        }
    }
    return {};
}

Status checkOrdered(const std::string& where, const std::string& minKey, double lo,
                    const std::string& maxKey, double hi) {
    if (lo > hi) {
        return valueError(
            where, maxKey,
            "expected >= " + minKey + " (" + numberText(lo) + "), found " + numberText(hi));
    }
    return {};
}

}  // namespace

Json SynthConfig::toJson() const {
    SynthConfig copy = *this;  // the field table needs mutable pointers
    Json j = Json::object();
    for (const char* section : kSections)
        j[section] = Json::object();
    for (const Field& f : fieldTable(copy)) {
        Json& target = f.section[0] ? j[f.section] : j;
        switch (f.kind) {
            case Field::Int:
                target[f.key] = *static_cast<const int*>(f.ptr);
                break;
            case Field::Double:
                target[f.key] = *static_cast<const double*>(f.ptr);
                break;
            case Field::Bool:
                target[f.key] = *static_cast<const bool*>(f.ptr);
                break;
        }
    }
    j[kAudioFeaturesKey] = audioFeatures.toJson();
    return j;
}

Result<SynthConfig> SynthConfig::fromJson(const Json& json, const std::string& where) {
    if (!json.is_object())
        return makeError(ErrorCode::Value,
                         where + ": expected synth config object, found " + jsonTypeName(json));
    SynthConfig c;
    const std::vector<Field> fields = fieldTable(c);

    std::set<std::string> topKeys = {kAudioFeaturesKey};
    for (const char* section : kSections)
        topKeys.insert(section);
    for (const Field& f : fields)
        if (!f.section[0])
            topKeys.insert(f.key);
    LS_TRY(checkUnknownKeys(json, topKeys, where, ""));

    for (const char* section : kSections) {
        auto it = json.find(section);
        if (it == json.end())
            continue;
        if (!it->is_object())
            return valueError(where, section, "expected object, found " + jsonTypeName(*it));
        std::set<std::string> known;
        for (const Field& f : fields)
            if (std::string(f.section) == section)
                known.insert(f.key);
        LS_TRY(checkUnknownKeys(*it, known, where, std::string(section) + "."));
    }

    for (const Field& f : fields) {
        const Json* parent = &json;
        if (f.section[0]) {
            auto section = json.find(f.section);
            if (section == json.end())
                continue;
            parent = &*section;
        }
        auto it = parent->find(f.key);
        if (it != parent->end())
            LS_TRY(readField(f, *it, where));
    }

    // Feature keys left out follow the corpus' own rates, so changing fps or sample_rate alone
    // does not make the config inconsistent.
    c.audioFeatures.sampleRate = c.sampleRate;
    c.audioFeatures.motionFps = c.fps;
    if (auto it = json.find(kAudioFeaturesKey); it != json.end()) {
        if (!it->is_object())
            return valueError(where, kAudioFeaturesKey,
                              "expected object, found " + jsonTypeName(*it));
        Json merged = c.audioFeatures.toJson();
        std::set<std::string> known;
        for (auto d = merged.begin(); d != merged.end(); ++d)
            known.insert(d.key());
        LS_TRY(checkUnknownKeys(*it, known, where, std::string(kAudioFeaturesKey) + "."));
        merged.update(*it);
        LS_ASSIGN_OR_RETURN(c.audioFeatures,
                            MelConfig::fromJson(merged, where + ": " + kAudioFeaturesKey));
    }
    LS_TRY(c.validate(where));
    return c;
}

Status SynthConfig::validate(const std::string& where) const {
    SynthConfig copy = *this;
    for (const Field& f : fieldTable(copy))
        LS_TRY(checkRange(f, where));
    const SpeechParams& s = speech;
    const ListenerStyle& l = listener;
    LS_TRY(checkOrdered(where, "speech.utterance_min_seconds", s.utteranceMinSeconds,
                        "speech.utterance_max_seconds", s.utteranceMaxSeconds));
    LS_TRY(checkOrdered(where, "speech.pause_min_seconds", s.pauseMinSeconds,
                        "speech.pause_max_seconds", s.pauseMaxSeconds));
    LS_TRY(checkOrdered(where, "speech.laugh_min_seconds", s.laughMinSeconds,
                        "speech.laugh_max_seconds", s.laughMaxSeconds));
    LS_TRY(checkOrdered(where, "listener.nod_cycles_min", l.nodCyclesMin, "listener.nod_cycles_max",
                        l.nodCyclesMax));
    LS_TRY(checkOrdered(where, "listener.nod_freq_min_hz", l.nodFreqMinHz,
                        "listener.nod_freq_max_hz", l.nodFreqMaxHz));
    if (conversationFrames() < windowFrames) {
        return valueError(
            where, "conversation_seconds",
            "expected at least window_frames / fps = " + numberText(windowFrames / fps) +
                " s, found " + numberText(conversationSeconds));
    }
    const MelConfig& a = audioFeatures;
    const std::string af = std::string(kAudioFeaturesKey) + ".";
    LS_TRY(a.validate(where + ": " + kAudioFeaturesKey));
    if (a.nMels != kMelBins)
        return valueError(where, af + "n_mels",
                          "expected " + std::to_string(kMelBins) +
                              " (the L2L audio width), found " + std::to_string(a.nMels));
    if (a.framesPerMotionFrame != kAudioPerMotionFrame)
        return valueError(where, af + "frames_per_motion_frame",
                          "expected " + std::to_string(kAudioPerMotionFrame) +
                              " (the L2L audio rate), found " +
                              std::to_string(a.framesPerMotionFrame));
    if (a.motionFps != fps)
        return valueError(
            where, af + "motion_fps",
            "expected fps (" + numberText(fps) + "), found " + numberText(a.motionFps));
    if (a.sampleRate != sampleRate)
        return valueError(where, af + "sample_rate",
                          "expected sample_rate (" + std::to_string(sampleRate) + "), found " +
                              std::to_string(a.sampleRate));
    return {};
}

int SynthConfig::conversationFrames() const {
    return static_cast<int>(std::lround(conversationSeconds * fps));
}

int SynthConfig::conversationSamples() const {
    return static_cast<int>(std::lround(conversationFrames() / fps * sampleRate));
}

int SynthConfig::windowsIn(int frames) const {
    if (frames < windowFrames || windowStride <= 0)
        return 0;
    return (frames - windowFrames) / windowStride + 1;
}

int SynthConfig::windowsPerConversation() const {
    return windowsIn(conversationFrames());
}

Result<SynthConfig> parseSynthConfig(const Json& json, const std::string& where, uint64_t* seed) {
    if (json.is_object() && json.value("format", Json()) == Json("ls-synth-config")) {
        auto config = json.find("config");
        if (config == json.end())
            return makeError(ErrorCode::NotFound, where + ": field 'config': missing");
        if (seed) {
            auto s = json.find("seed");
            if (s == json.end() || !s->is_number_unsigned())
                return makeError(ErrorCode::Value,
                                 where + ": field 'seed': expected unsigned integer");
            *seed = s->get<uint64_t>();
        }
        return SynthConfig::fromJson(*config, where + ": config");
    }
    return SynthConfig::fromJson(json, where);
}

Result<SynthConfig> loadSynthConfig(const std::string& path, uint64_t* seed) {
    LS_ASSIGN_OR_RETURN(Json json, readJsonFile(path));
    return parseSynthConfig(json, path, seed);
}

}  // namespace ls
