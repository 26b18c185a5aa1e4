#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/audio/audiobuffer.h"
#include "core/base/progress.h"
#include "core/base/result.h"
#include "core/metrics/bootstrap.h"
#include "core/motion/motionsequence.h"
#include "core/synth/conversation.h"

namespace ls {

// Conversation-level, event-locked evaluation: does a listener respond after the speaker's cues
// (pause onsets, laughs, emphasis) more than at random moments, how often, how soon and how
// strongly? docs/evaluation.md, "Event-locked evaluation (per cue)", defines every figure.
// Everything here is pure (motion + event lists in, numbers out); cueconversation.h reads the
// folders and cuemethods.h builds the long-form methods.

// The responses scored after every cue type.
enum class CueResponse { Nod, MirrorSmile, BrowRaise };

// "nod", "mirror_smile", "brow_raise".
const char* cueResponseName(CueResponse response);
std::vector<CueResponse> cueResponses();
// The cue types of the event log, in report order: "pause_onset", "laugh", "emphasis".
std::vector<std::string> cueTypes();
// Whether the event log says the planted listener answered `event` with a response that moves
// `response`'s signal: nod <- "nod"; mirror_smile <- "mirror_smile" or "smile" (the small smile
// of a pause onset, same expression column); brow_raise <- "brow_raise".
bool plantedAs(const SynthEvent& event, CueResponse response);

// The size of a response an animator can see, in the units of responseSize: a nod of 0.02 rad
// peak to peak (about 1 degree), a smile rise of 0.3, a brow rise of 0.25 (docs/evaluation.md,
// "Cues in the studio"). A planted nod is 0.06-0.2 rad, a mirror smile 1.0-1.4, a brow raise
// 0.6-1.0. The studio judges cues with these (cuemarks.h); the evaluation reports its hit and
// false-alarm rates at them too, beside those at the ground truth's own threshold.
double visibleThreshold(CueResponse response);

// Windows and sizes of the measures, in motion frames (30 fps). The defaults are documented in
// docs/evaluation.md.
struct CueResponseOptions {
    int windowFrames = 60;          // response window after a cue: [cue, cue + 60), 2 s
    int nodOffsetFrames = 3;        // the nod window starts at cue + 3
    int highPassFrames = 15;        // nod size: pitch minus its centred 15-frame (0.5 s) average
    int onsetHighPassFrames = 7;    // nod latency: the same with a 7-frame average (see the docs)
    int baselineFrames = 10;        // smile / brow: baseline = mean of the 10 frames before the cue
    int smileColumn = kSynthSmile;  // expression column of the smile signal
    int browColumn = kSynthBrowRaise;  // expression column of the brow signal
    int randomMoments = 200;           // random moments per conversation and (cue type, response)
    int separationFrames = 60;         // random moments keep this far from the row's cues and
                                       // from planted responses of the row's response type
    int minRandomMoments = 20;         // fewer (a conversation of short utterances): no AUC
                                       // or false alarms for it, only hits and sizes
    double thresholdPercentile = 95;   // threshold: this percentile of GT random-moment sizes
    int postureFrames = 31;            // head posture: the centred 31-frame (1 s) average
    int bootstrap = 200;               // bootstrap resamples (0: no intervals)
    double level = 0.95;               // confidence level of the intervals
    uint64_t seed = 1;                 // random moments and bootstrap
};

// A per-frame response signal and its onset detector input.
struct ResponseSignals {
    std::vector<double> size;   // nod: high-passed pitch (rad); smile / brow: the column
    std::vector<double> onset;  // nod: pitch high-passed with onsetHighPassFrames; else = size
};

// The centred moving average of `x` over `frames` frames (odd; even is rounded up), the mean of
// the frames that exist near the ends.
std::vector<double> centredMovingAverage(const std::vector<double>& x, int frames);
// x minus its centred moving average.
std::vector<double> highPass(const std::vector<double>& x, int frames);

ResponseSignals responseSignals(const MotionSequence& listener, CueResponse response,
                                const CueResponseOptions& options);

// Response size after `frame`: nod: peak-to-peak of the high-passed pitch over
// [frame + nodOffsetFrames, frame + windowFrames); smile / brow: max over [frame, frame +
// windowFrames) minus the mean of the baselineFrames before `frame` (the value at `frame` when
// there are none). NaN when the window does not fit in the sequence.
double responseSize(const ResponseSignals& signals, CueResponse response, int frame,
                    const CueResponseOptions& options);

// Cue-relative frame of the first departure by more than threshold / 2 in the response window
// (nod: |onset signal| from frame + nodOffsetFrames; smile / brow: value - pre-cue baseline);
// -1 when there is none.
int responseLatency(const ResponseSignals& signals, CueResponse response, int frame,
                    double threshold, const CueResponseOptions& options);

// A seeded sample (sorted, without repetition) of up to options.randomMoments frames m with the
// whole measurement window inside the sequence (baselineFrames <= m <= frames - windowFrames),
// at least separationFrames away from every cue of `cueType` (|m - cue| >= separation) and from
// every planted response of `response`'s kind (m <= start - separation or m >= end +
// separation). Fewer when fewer frames qualify.
std::vector<int> randomMoments(int frames, const std::vector<SynthEvent>& events,
                               const std::string& cueType, CueResponse response,
                               const CueResponseOptions& options, uint64_t seed);

// Area under the ROC curve of `positives` against `negatives` (Mann-Whitney U / (n m), ties
// counted half); NaN when either side is empty. The weighted form treats the weights as
// multiplicities (bootstrap counts). Non-finite values are skipped.
double mannWhitneyAuc(const std::vector<double>& positives, const std::vector<double>& negatives);
double mannWhitneyAuc(const std::vector<double>& positives,
                      const std::vector<double>& positiveWeights,
                      const std::vector<double>& negatives,
                      const std::vector<double>& negativeWeights);

// The q-quantile (0..1) of the finite values with integer multiplicities `weights` (linear
// interpolation between order statistics of the expanded sample, numpy's default); NaN if none.
double weightedQuantile(const std::vector<double>& values, const std::vector<double>& weights,
                        double q);

// One conversation to score: its planted event log and ground-truth listener, and the speaker
// side for methods that need it (may be empty in tests).
struct CueConversation {
    std::string id;                  // report label ("test/conv_000" or the folder name)
    std::string folder;              // where it was read from ("" when built in code)
    std::vector<SynthEvent> events;  // sorted by frame
    MotionSequence listener;         // ground truth, frames x 56
    MotionSequence speaker;          // frames x 56 or empty
    AudioBuffer speakerAudio;        // empty when not loaded
    std::string audioPath;           // speaker.wav or a media file FFmpeg decodes ("" if none)
    bool simulation = false;         // the event log says it is synthetic ("simulation": true)
    int frames() const { return listener.frames(); }
};

// Listener motion of conversation `conversation` (index into the evaluated list), draw
// `sample` (0..samples-1), frames x 56 in raw units with the conversation's frame count.
using CueListenerSource = std::function<Result<MotionSequence>(int conversation, int sample)>;

// A method to score: a name and a listener source; stochastic methods have samples > 1.
struct CueMethod {
    std::string name;
    int samples = 1;
    CueListenerSource listener;
};

// The figures of one method on one set of cues. Intervals: bootstrap percentile intervals over
// cues (and random moments, independently, for AUC and false alarms); NaN where undefined.
struct CueFigures {
    int cues = 0;                    // distinct cues (each scored once per sample)
    int samples = 0;                 // draws of the method pooled
    int randomMoments = 0;           // distinct random moments
    int hits = 0;                    // cue observations above the threshold (pooled over samples)
    Estimate auc;                    // cue-locked vs random-moment sizes, pooled over samples
    Estimate hitRate;                // fraction of cue observations above the threshold
    Estimate falseAlarmRate;         // fraction of random-moment observations above it
    Estimate visibleHitRate;         // the same two at visibleThreshold(response): what an
    Estimate visibleFalseAlarmRate;  // animator would see, whatever the GT's noise level
    Estimate latencyMedian;          // frames after the cue, over the hits
    double latencyQ1 = std::numeric_limits<double>::quiet_NaN();  // quartiles of the hits'
    double latencyQ3 = std::numeric_limits<double>::quiet_NaN();  // latencies (NaN: no hit)
    // The same over the visible hits, at the visible threshold (the first frame past half of
    // it): when a response an animator sees starts, whatever motion below it came first.
    Estimate visibleLatencyMedian;
    double visibleLatencyQ1 = std::numeric_limits<double>::quiet_NaN();
    double visibleLatencyQ3 = std::numeric_limits<double>::quiet_NaN();
    Estimate sizeRelativeToGt;  // mean cue-locked size / GT's on the same cues
    double meanSize = std::numeric_limits<double>::quiet_NaN();
    double meanRandomSize = std::numeric_limits<double>::quiet_NaN();
    std::vector<double> sampleAuc;  // AUC of each sample alone
};

struct CueMethodResult {
    std::string method;
    CueFigures overall;
    std::vector<CueFigures> perConversation;  // aligned with CueReport::conversations
};

// One (cue type, response) pair on all cues of the type, or on the cues the planted listener
// answered with that response (answeredOnly).
struct CueRow {
    std::string cue;
    CueResponse response = CueResponse::Nod;
    bool answeredOnly = false;
    double threshold = 0;  // the response type's GT threshold
    // Median event-log lag of the planted responses among the row's cues (NaN: none).
    double plantedLagMedian = std::numeric_limits<double>::quiet_NaN();
    int skippedCues = 0;  // cues whose window runs past the end of the motion
    // Random moments in the first 2 s of their conversation, where a generated take starts from
    // nothing: where cues are dense, most of the cue-free time is there (docs/evaluation.md).
    int earlyMoments = 0;
    std::vector<CueMethodResult> methods;  // GT first, then the methods in the order given
};

// One Table 2 variant (docs/evaluation.md, "Table 2") scored per cue: the report's methods that
// are its bundles, one per training seed.
struct CueVariant {
    std::string label;                 // "a", "Full", ...
    std::vector<std::string> methods;  // method names in the report
};

// How a method moves the head over whole conversations (docs/evaluation.md, "Head posture"): the
// spread (standard deviation over a conversation, averaged over conversations and samples) of
// each head rotation axis, split into the posture (the centred postureFrames average of the axis)
// and the motion about it (the rest: nods, shakes, jitter).
struct PostureFigures {
    std::string method;
    std::array<double, 3> spread{};         // pitch, yaw, roll (rad)
    std::array<double, 3> postureSpread{};  // of the posture
    std::array<double, 3> motionSpread{};   // of the motion about it
    // Where the head is held against the GT's: the mean over frames of the axis minus the
    // conversation's GT listener's, averaged over conversations and samples (signed, rad; 0 for
    // the GT). A listener that holds its head pitched after its nods leans in pitch.
    std::array<double, 3> lean{};
    // The same relative to the GT's (NaN where the GT's is 0).
    std::array<double, 3> spreadRelativeToGt{}, postureSpreadRelativeToGt{},
        motionSpreadRelativeToGt{};
};

struct CueReport {
    CueResponseOptions options;
    // Set by the caller when methods are variants' seeds; the reports then summarise each
    // variant: the mean over its methods, and the lowest and highest of them.
    std::vector<CueVariant> variants;
    std::vector<std::string> conversations;  // ids
    std::vector<std::string> methods;        // "GT", then the methods' names
    std::vector<int> methodSamples;          // samples of each method
    std::vector<double> thresholds;          // per cueResponses() entry
    std::vector<CueRow> rows;                // per cue type, response: "all", then "answered"
    std::vector<PostureFigures> posture;     // "GT", then the methods
};

// Scores the ground truth (each conversation's own listener, as method "GT") and then every
// method. Thresholds per response type come from the GT's random-moment sizes (pooled over the
// conversations and the cue types' random-moment sets). Errors: no conversation; a method's
// motion with the wrong frame count (Mismatch) or a non-finite value (Value), naming the
// method and the conversation; errors of a method passed on with both names. Cancellable.
Result<CueReport> evaluateCueResponses(const std::vector<CueConversation>& conversations,
                                       const std::vector<CueMethod>& methods,
                                       const CueResponseOptions& options,
                                       Progress& progress = nullProgress());

// The row of `report` for (cue, response, subset); nullptr when absent.
const CueRow* findCueRow(const CueReport& report, const std::string& cue, CueResponse response,
                         bool answeredOnly);
// The figures of `method` in `row`; nullptr when absent.
const CueFigures* findCueFigures(const CueRow& row, const std::string& method);

}  // namespace ls
