#pragma once

#include <string>
#include <vector>

#include "core/base/result.h"
#include "core/motion/motionsequence.h"

namespace ls {

// A non-destructive change of a performance over frames [begin, end), applied after decoding
// (the tokens stay as they are): optional Gaussian smoothing along time, then a gain on the
// motion's deviation from rest (all parameters zero), for the face (expression 0:50 and jaw
// 53:56) and the head rotation (50:53) separately. Soft edges: the change fades in over the
// `edgeFrames` before `begin` and out over those after `end` (raised cosine), so no jump
// appears; frames further out are left bit-identical.
struct MotionAdjustment {
    int begin = 0;
    int end = 0;
    double expressionGain = 1.0;  // 0 .. kMaxGain
    double rotationGain = 1.0;    // 0 .. kMaxGain
    double smoothingFrames = 0;   // Gaussian sigma in frames, 0 .. kMaxSmoothing; 0 = none
    int edgeFrames = 6;           // 0 .. kMaxEdge

    static constexpr double kMaxGain = 3.0;
    static constexpr double kMaxSmoothing = 30.0;
    static constexpr int kMaxEdge = 90;

    bool operator==(const MotionAdjustment& o) const {
        return begin == o.begin && end == o.end && expressionGain == o.expressionGain &&
               rotationGain == o.rotationGain && smoothingFrames == o.smoothingFrames &&
               edgeFrames == o.edgeFrames;
    }
    bool operator!=(const MotionAdjustment& o) const { return !(*this == o); }

    // Does nothing (gains 1, no smoothing).
    bool identity() const {
        return expressionGain == 1.0 && rotationGain == 1.0 && smoothingFrames == 0.0;
    }
    // How much of the change frame t gets: 1 inside [begin, end), 0 beyond the edges.
    double weight(int t) const;
    // The frames it touches, edges included, clamped to [0, frames).
    int firstFrame() const { return std::max(begin - edgeFrames, 0); }
    int lastFrame(int frames) const { return std::min(end + edgeFrames, frames); }
};

// Value error naming `what` and the field for a range that is empty or outside [0, frames) or a
// gain, smoothing or edge out of its bounds (or not finite).
Status checkAdjustment(const MotionAdjustment& a, int frames, const std::string& what);

// Applies the adjustments in order (a later one sees the earlier ones' result).
void applyAdjustments(MotionSequence& motion, const std::vector<MotionAdjustment>& adjustments);

}  // namespace ls
