#pragma once

#include <utility>
#include <vector>

#include "core/audio/audiobuffer.h"
#include "core/synth/conversation.h"

namespace ls {

// One syllable found in a recording: an energy peak between two energy minima.
struct AnalysedSyllable {
    double start = 0, end = 0;  // seconds
    double peakTime = 0;        // the energy peak
    double peakDb = 0;          // frame energy at the peak, dB relative to the loud level
    double f0 = 0;              // pitch at the peak in Hz; 0 when unvoiced
    double voicedFraction = 0;  // share of the syllable's frames that are voiced
    bool emphasis = false;
};

// The speech structure of a real recording, in the terms the synthetic speaker uses
// (docs/synthetic.md, "Speech from a recording").
struct SpeechAnalysis {
    double duration = 0;
    std::vector<SpeechSegment> segments;      // utterance / laugh / pause, in order, covering all
    std::vector<AnalysedSyllable> syllables;  // of utterances (laugh pulses excluded)
    std::vector<std::pair<double, double>> pauses;  // onset, end
    struct Laugh {
        double start = 0, end = 0;
        std::vector<std::pair<double, double>> pulses;  // start, duration
    };
    std::vector<Laugh> laughs;
    double medianF0 = 0;
};

// Finds utterances, pauses (>= 0.25 s below the speech level), syllables (energy peaks),
// emphasis (a syllable clearly louder or higher than its utterance's typical one) and laughs
// (runs of >= 3 short pulses, breathy or far above the speaking pitch) from short-time energy and
// autocorrelation pitch (10 ms hop). Works on any rate; mono expected (channels are averaged by the
// loaders).
SpeechAnalysis analyseSpeech(const AudioBuffer& audio);

// A conversation whose speaker is the recording: its audio is the recording (resampled to
// config.sampleRate, length from the recording), the speaker's motion and the planted cues
// follow the analysed structure, and the listener policy responds to those cues as in
// generateConversation. Deterministic in (config, recording, seed). `config` must be valid.
Conversation conversationFromSpeech(const SynthConfig& config, const AudioBuffer& speech,
                                    uint64_t seed);

}  // namespace ls
