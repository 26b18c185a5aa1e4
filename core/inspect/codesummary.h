#pragma once

#include <string>
#include <vector>

#include "core/base/result.h"
#include "core/face/facemodel.h"
#include "core/model/modelbundle.h"
#include "core/motion/motionsequence.h"

namespace ls {

// What one code of the codebook looks like (docs/inspector.md, "Code summaries"). Measured on
// the code's snippet: a run of tokensPerSpan() copies of the code decoded with the VQ decoder
// (spanFrames frames, denormalised). Angles in radians, lip curvature in mouth widths
// (facemeasures.h), relative to the face's neutral pose.
struct CodeSummary {
    int code = 0;
    double jawMean = 0, jawRange = 0;      // jaw opening (column 53)
    double lipMean = 0, lipRange = 0;      // lip curvature minus the neutral face's
    double lipDelta = 0;                   // last window's mean minus the first window's
    double pitchMean = 0, pitchRange = 0;  // head pitch (nod axis, > 0 down)
    double pitchSpeed = 0;                 // peak |pitch velocity|, rad/s
    double yawRange = 0;
    double expressionEnergy = 0;        // RMS of the 50 expression coefficients
    std::vector<int> dominant;          // the 3 expression components of largest mean |value|
    std::vector<double> dominantValue;  // their mean (signed) values
    double roundTrip = 0;  // fraction of the snippet's tokens that re-encode to this code
    std::string label;     // from codeLabel()
};

// Label thresholds (docs/inspector.md lists them with the reasoning). A snippet gets every tag
// whose test passes, in this order, joined by " + " (at most two); none: "still" when all ranges
// are below the still limits, else "hold".
struct LabelThresholds {
    double nodPitchRange = 0.04;  // rad (2.3 degrees) of pitch range ...
    double nodPitchSpeed = 0.15;  // ... and this peak pitch speed (rad/s): "nod"
    double smileDelta = 0.015;    // lip curvature rise over the snippet: "smile onset"
    double smileMean = 0.02;      // mean lip curvature above neutral: "smile" (-: "frown")
    double jawOpenMean = 0.06;    // rad of mean jaw opening: "mouth open"
    double jawMoveRange = 0.04;   // rad of jaw range: "mouth moves"
    double turnYawRange = 0.06;   // rad of yaw range: "head turn"
    double tiltPitchMean = 0.08;  // |mean pitch| rad: "head down" / "head up"
    double stillPitchRange = 0.012, stillJawRange = 0.012, stillLipRange = 0.006;
    // relabelAgainstCodebook: percentiles and the minimum distance from the median.
    double relativeLow = 0.15, relativeHigh = 0.85;
    double relativeFloorPitch = 0.02, relativeFloorLip = 0.0005, relativeFloorJaw = 0.002;
};

// The label of a summary under `thresholds`.
std::string codeLabel(const CodeSummary& summary, const LabelThresholds& thresholds = {});

// Pose tags relative to the whole codebook (a run of one token decodes to a nearly held pose,
// so the absolute motion tags above rarely fire on a trained model): a code whose mean pitch,
// mean lip curvature or mean jaw opening lies at or beyond the codebook's 85th (15th)
// percentile, and at least `relativeFloor*` from the codebook median, gets "head down" ("head
// up"), "smile" ("lips down") or "mouth open" after its motion tags (at most two in all).
// Replaces "still"/"hold" when a pose tag applies. summariseCodes calls it.
void relabelAgainstCodebook(std::vector<CodeSummary>& summaries,
                            const LabelThresholds& thresholds = {});

// Measures one snippet (denormalised motion). The face gives the lip curvature (NotFound if it
// has no landmarks). `code` and `roundTrip` are left for the caller.
Result<CodeSummary> summariseSnippet(const MotionSequence& snippet, const FaceModel& face,
                                     const LabelThresholds& thresholds = {});

// Every code's snippet (K rows): a run of tokensPerSpan() copies of the code decoded with the
// VQ decoder, in the model's normalised space. Unsupported for NoVQ models.
Result<std::vector<MotionSequence>> decodeCodeSnippets(const ModelBundle& bundle);

// Decodes every code's snippet (K rows) and summarises each, including the decode/re-encode
// round trip. Unsupported for NoVQ models. `snippets`, when given, receives the decoded
// snippets (denormalised).
Result<std::vector<CodeSummary>> summariseCodes(const ModelBundle& bundle, const FaceModel& face,
                                                std::vector<MotionSequence>* snippets = nullptr,
                                                const LabelThresholds& thresholds = {});

// The share of codes whose snippet re-encodes to the code in most (> half) of its tokens.
double roundTripRate(const std::vector<CodeSummary>& summaries);

}  // namespace ls
