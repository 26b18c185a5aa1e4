#pragma once

#include <cstdint>
#include <string>

#include "core/audio/melspectrogram.h"
#include "core/base/json.h"
#include "core/base/result.h"

namespace ls {

// Every parameter of the synthetic dyadic corpus (docs/synthetic.md lists each JSON key with
// its default and meaning). Times are in seconds unless the name says frames; angles in
// radians; expression amplitudes in FLAME expression-coefficient units (roughly -2..2).
// In JSON each group below is an object under the key given in its comment, fields in
// snake_case (e.g. "listener": {"lag_mean_frames": 17}).

// "speech": the speaker's turn structure.
struct SpeechParams {
    double leadInSeconds = 0.5;        // silence before the first utterance
    double utteranceMinSeconds = 1.0;  // utterance length, uniform in [min, max]
    double utteranceMaxSeconds = 4.0;
    double pauseMinSeconds = 0.3;  // pause length, uniform in [min, max]
    double pauseMaxSeconds = 1.5;
    double syllableRateHz = 4.5;        // syllables per second inside utterances
    double syllableRateJitter = 0.25;   // relative spread of each syllable's duration
    double emphasisProbability = 0.08;  // per syllable
    double laughProbability = 0.15;     // per utterance: a laughter burst follows it
    double laughMinSeconds = 0.5;       // laughter length, uniform in [min, max]
    double laughMaxSeconds = 1.5;
};

// "voice": the source-filter speech synthesiser.
struct VoiceParams {
    double pitchMeanHz = 120.0;           // speaker's mean f0
    double pitchJitterSemitones = 2.0;    // spread of each utterance's base pitch
    double declinationSemitones = 3.0;    // pitch fall from utterance start to end
    double emphasisPitchSemitones = 3.0;  // pitch rise on an emphasised syllable
    double emphasisGain = 1.6;            // loudness factor of an emphasised syllable
    double unvoicedProbability = 0.35;    // a syllable starts with a noise burst (fricative)
    double amplitude = 0.12;              // RMS of a voiced syllable nucleus (full scale 1)
    double unvoicedGain = 0.35;           // fricative RMS relative to `amplitude`
    double laughGain = 0.8;               // laughter RMS relative to `amplitude`
    double breathiness = 0.05;            // aspiration noise mixed into voicing
    double noiseFloor = 0.0005;           // background noise RMS (pauses are near silent)
};

// "speaker_motion": how the talking person moves.
struct SpeakerMotionParams {
    double jawOpenRad = 0.22;          // jaw rotation about x at a fully open syllable
    double mouthOpenExpression = 1.2;  // expression[0] at a fully open syllable
    double laughJawRad = 0.18;         // jaw opening while laughing
    double laughSmile = 1.5;           // expression[1] while laughing
    double emphasisBrow = 1.0;         // expression[2] peak on an emphasised syllable
    double emphasisNodRad = 0.06;      // head pitch (down) peak on an emphasised syllable
    double talkingHeadRad = 0.015;     // head pitch following the speech envelope
    double swayRad = 0.05;             // amplitude of slow head sway per axis
    double blinkRateHz = 0.35;         // mean blinks per second
    double blinkAmplitude = 1.5;       // expression[3] at a closed lid
    double lipPressProbability = 0.3;  // per pause onset: a short lip press
    double lipPress = 0.6;             // expression[4] peak of that press
    double expressionNoise = 0.08;     // std of the slow noise on expression[5:50]
};

// "listener": the planted listener policy and style (docs/synthetic.md, "Listener policy").
struct ListenerStyle {
    double pNod = 0.6;              // at a pause onset: nod with this probability
    double pAlt = 0.5;              // otherwise an alternative response with this probability
    double altBrowFraction = 0.5;   // share of alternatives that are brow raises (rest: smiles)
    double pSmile = 0.7;            // on speaker laughter: mirror smile with this probability
    double smileHoldSeconds = 1.5;  // the mirror smile is held this long after laughter ends
    double lagMeanFrames = 17.0;    // mean response lag (the paper's measured 17 frames)
    double lagJitterFrames = 3.0;   // std of the lag (normal, truncated at 3 std, >= 0)
    int nodCyclesMin = 1;           // nod cycles, uniform integer in [min, max]
    int nodCyclesMax = 3;
    double nodFreqMinHz = 2.0;  // nod frequency, uniform in [min, max]
    double nodFreqMaxHz = 3.0;
    double nodAmplitudeRad = 0.08;   // head pitch (down) peak of the first nod cycle
    double amplitudeJitter = 0.2;    // relative std of every response's peak (clamped to +-2.5 std)
    double browAmplitude = 0.8;      // expression[2] peak of a brow raise response
    double altSmileAmplitude = 0.6;  // expression[1] peak of a small-smile response
    double mirrorSmileAmplitude = 1.2;  // expression[1] of a mirror smile
    double blinkRateHz = 0.25;
    double blinkAmplitude = 1.5;
    double swayRad = 0.03;             // amplitude of slow head sway per axis
    double postureShiftRateHz = 0.05;  // mean posture shifts per second
    double postureShiftRad = 0.05;     // std of a posture shift's new head offset per axis
    double jawRestRad = 0.01;          // jaw opening at rest
    double jawNoiseRad = 0.002;        // std of the slow jaw noise (the jaw stays nearly still)
    double expressionNoise = 0.05;     // std of the slow noise on expression[5:50]
};

struct SynthConfig {
    int trainConversations = 8;
    int testConversations = 2;
    double conversationSeconds = 60.0;
    double fps = 30.0;
    int sampleRate = 16000;
    int windowFrames = 64;  // L2L sequence length T (the released data: 64)
    int windowStride = 32;  // frames between window starts when cutting conversations
    // Apply the reference's bilateral filter (core/motion/smoothing.h) to both motions, as the
    // released data were; off by default so the planted timing is exact.
    bool smoothMotion = false;

    SpeechParams speech;
    VoiceParams voice;
    SpeakerMotionParams speakerMotion;
    ListenerStyle listener;
    MelConfig audioFeatures;  // JSON key "audio_features"

    // Every parameter, grouped as described above (MelConfig::toJson under "audio_features").
    Json toJson() const;
    // Missing keys keep their defaults. An unknown key (a typo) is an InvalidArgument error
    // naming it; a wrong type, an out-of-range value or an inconsistent pair (min > max,
    // audio features that do not match fps / sample rate / 128 mels) is a Value error naming
    // the key. `where` prefixes messages (a file name).
    static Result<SynthConfig> fromJson(const Json& json, const std::string& where);
    // The range and consistency checks of fromJson, for configs built in code.
    Status validate(const std::string& where) const;

    int conversationFrames() const;   // round(conversationSeconds * fps)
    int conversationSamples() const;  // samples spanning exactly conversationFrames()
    // Windows cut from one conversation: (frames - windowFrames) / windowStride + 1.
    int windowsPerConversation() const;
    // Windows cut from `frames` frames (a recording's conversation may be shorter).
    int windowsIn(int frames) const;
};

// Reads a config file: a bare config object, or a synth_config.json written by writeCorpus
// (format "ls-synth-config": its "config" member is used and its seed stored in `*seed` when
// `seed` is non-null). Errors name the file.
Result<SynthConfig> loadSynthConfig(const std::string& path, uint64_t* seed = nullptr);
// The same from parsed JSON; `where` names the source in messages.
Result<SynthConfig> parseSynthConfig(const Json& json, const std::string& where,
                                     uint64_t* seed = nullptr);

}  // namespace ls
