#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/audio/audiobuffer.h"
#include "core/base/json.h"
#include "core/motion/motionsequence.h"
#include "core/synth/synthconfig.h"

namespace ls {

// Expression components the synthetic corpus gives a meaning to (docs/synthetic.md,
// "Expression components"). Positive values are the named action; the remaining components
// 5..49 carry small slow noise, partly correlated with speech.
inline constexpr int kSynthMouthOpen = 0;  // lips part / mouth opens (with the jaw)
inline constexpr int kSynthSmile = 1;      // mouth corners up and back
inline constexpr int kSynthBrowRaise = 2;  // both brows up
inline constexpr int kSynthBlink = 3;      // upper lids down (about 1.5: closed)
inline constexpr int kSynthLipPress = 4;   // lips pressed together

// One planted cue of the speaker and, for cues the listener policy reacts to, the listener's
// response. Frames are motion frames of the conversation (30 fps by default).
struct SynthEvent {
    // The cue: "pause_onset" (speech stops), "laugh" (a laughter burst starts) or "emphasis"
    // (an emphasised syllable's peak).
    std::string type;
    int frame = 0;     // the cue's first frame
    int endFrame = 0;  // the cue's end (pause end, laughter end; == frame for emphasis), exclusive
    // The listener's response: "nod", "brow_raise", "smile" or "none" for a pause onset;
    // "mirror_smile" or "none" for a laugh; "" for cues the policy ignores (emphasis).
    std::string response;
    int responseFrame = -1;     // first frame of the response; -1 for none
    int responseEndFrame = -1;  // frame after which the response has fully decayed; -1 for none
    // responseFrame - frame. Drawn for every policy cue; -1 where there is no response.
    int lagFrames = -1;
    int nodCycles = 0;          // nod only
    double nodFrequencyHz = 0;  // nod only
    // Peak of the response (nod: head pitch in rad; others: expression coefficient); 0 for none.
    double amplitude = 0;

    // {"type", "frame", "end_frame", "response", "response_frame", "response_end_frame",
    //  "lag_frames", "nod_cycles", "nod_frequency_hz", "amplitude"} (nod fields only for nods).
    Json toJson() const;
};

// A stretch of the speaker's audio: "utterance", "laugh" or "pause", [start, end) seconds.
struct SpeechSegment {
    std::string kind;
    double start = 0;
    double end = 0;
};

// One long synthetic dyadic conversation.
struct Conversation {
    uint64_t seed = 0;
    AudioBuffer speakerAudio;             // config.sampleRate, exactly spanning the motion frames
    MotionSequence speaker;               // frames x 56 at config.fps
    MotionSequence listener;              // frames x 56 at config.fps
    std::vector<SynthEvent> events;       // sorted by frame
    std::vector<SpeechSegment> segments;  // in time order, covering the whole conversation
};

// Generates one conversation. Deterministic in (config, seed); the speech structure, the
// voice, the speaker's motion and the listener's behaviour draw from separate streams, so
// e.g. changing a voice parameter leaves the listener's choices unchanged. `config` must be
// valid (SynthConfig::validate); an invalid one is a broken invariant (std::invalid_argument).
Conversation generateConversation(const SynthConfig& config, uint64_t seed);

// Another draw of the planted listener over the same cues: the policy and style of
// `config.listener` applied to the cues of `events` (their types, frames and end frames; any
// response fields are ignored), with the responses and the idle motion (blinks, sway, posture,
// noise) drawn from `seed` the way generateConversation draws them from a conversation's seed.
// Given a conversation's own seed and config, it reproduces that conversation's listener
// exactly. `responses`, when not null, receives the cues with the responses this draw chose.
// What a perfect model of the planted stochastic listener generates: the floor of the figures
// (per cue, Table 1) that any model of it can reach. `frames` >= 1; `config` must be valid.
MotionSequence redrawListener(const std::vector<SynthEvent>& events, const SynthConfig& config,
                              int frames, uint64_t seed,
                              std::vector<SynthEvent>* responses = nullptr);

}  // namespace ls
