#pragma once

#include <string>
#include <vector>

#include "core/eval/cueresponse.h"
#include "core/motion/motionsequence.h"
#include "core/synth/speechanalysis.h"

namespace ls {

// What the studio shows an animator about the speaker's cues in a clip of any speech: where
// they are (from analyseSpeech, no event log needed) and whether a listener performance
// answered each one. The measures are the per-cue evaluation's (cueresponse.h); the thresholds
// are fixed sizes, not fitted to a ground truth, so any performance can be judged alone.

// A cue in the speaker's speech, in motion frames.
struct SpeechCue {
    std::string type;  // "pause_onset", "laugh" or "emphasis" (cueTypes())
    int frame = 0;     // onset
    int endFrame = 0;  // end of the pause, the laugh or the emphasised syllable (> frame)
};

// The cues of `speech`, sorted by frame: every pause onset, laugh start and emphasised
// syllable's peak, at `fps`.
std::vector<SpeechCue> speechCues(const SpeechAnalysis& speech, double fps);

// Sizes above which a response counts, in the units of responseSize: docs/evaluation.md,
// "Cues in the studio". A planted synthetic nod is 0.06-0.2 rad peak to peak, a mirror smile
// 1.0-1.4, a brow raise 0.6-1.0; the ground truth's 95th percentile at random moments is below
// a third of each.
struct CueJudgeOptions {
    CueResponseOptions measure;  // windows and filters (the evaluation's defaults)
    // Defaults: visibleThreshold (cueresponse.h).
    double nodThreshold = visibleThreshold(CueResponse::Nod);  // rad, peak to peak, high-passed
    double smileThreshold = visibleThreshold(CueResponse::MirrorSmile);  // smile rise
    double browThreshold = visibleThreshold(CueResponse::BrowRaise);     // brow-raise rise
    double threshold(CueResponse response) const;
};

// How a performance met one cue.
struct CueVerdict {
    SpeechCue cue;
    // The responses the cue type is answered with: pause onset -> nod, mirror smile, brow raise
    // (the back-channel and its alternatives); laugh -> mirror smile; emphasis -> none.
    std::vector<CueResponse> expected;
    bool scored = false;     // the whole response window lies inside the performance
    bool responded = false;  // some expected response above its threshold
    // The strongest response relative to its threshold (meaningful when responded), its size
    // and its onset after the cue in frames (-1 when none).
    CueResponse response = CueResponse::Nod;
    double size = 0;
    int latency = -1;
};

std::vector<CueResponse> expectedResponses(const std::string& cueType);

// One verdict per cue, in order. `listener` in raw units (frames x 56).
std::vector<CueVerdict> judgeCues(const std::vector<SpeechCue>& cues,
                                  const MotionSequence& listener,
                                  const CueJudgeOptions& options = {});

// Scored cues of `type` and how many were answered.
struct CueTally {
    int scored = 0;
    int responded = 0;
    int nods = 0;  // answered with a nod
    // The median onset of the answers, in frames after their cues (the lower middle value of an
    // even count); -1 when none was answered.
    int medianLatency = -1;
};
CueTally tallyCues(const std::vector<CueVerdict>& verdicts, const std::string& type);

}  // namespace ls
