#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

#include "core/base/result.h"
#include "core/face/facemodel.h"
#include "core/motion/motionsequence.h"

namespace ls {

// A listener performance as the CSV that Live Link Face writes per take, the ARKit
// 52-blendshape layout that drives MetaHumans and most ARKit rigs (docs/formats.md,
// "ARKit / Live Link Face CSV"): a header "Timecode,BlendShapeCount,<52 ARKit names in
// PascalCase>,HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,
// RightEyePitch,RightEyeRoll", then one row per frame: the timecode HH:MM:SS:FF.mmm (FF the
// frame within the second, mmm thousandths of a frame), the count 61, the 52 blendshape values
// in [0, 1] and the nine angles in radians.

inline constexpr int kArkitBlendshapes = 52;
inline constexpr int kLiveLinkValues = 61;  // 52 blendshapes + head and eye yaw/pitch/roll

// The 52 names, in Live Link Face's column order.
const std::array<const char*, kArkitBlendshapes>& arkitBlendshapeNames();
// The header line, without a line break.
std::string liveLinkFaceHeader();
// Frame `frame` of a take at `fps`, from 00:00:00:00.000.
std::string liveLinkTimecode(int frame, double fps);

// The proxy head's five semantic components (core/synth: mouth open, smile, brow raise, blink,
// lip press) as a linear function of a face's 50 expression coefficients. For the proxy head
// it is the identity on components 0-4. For another face (a user FLAME model) it is fitted
// once, by least squares of that face's expression offsets against the proxy's semantic
// shapes on the 68 landmarks: an approximation, whose quality `landmarkR2` reports (the share
// of the face's landmark motion over its expression components that the five shapes explain).
struct ArkitMapping {
    Eigen::Matrix<double, 5, kExpressionDims> semantic =
        Eigen::Matrix<double, 5, kExpressionDims>::Zero();
    bool fitted = false;
    double landmarkR2 = 1.0;
    std::string face;
};

// NotFound naming the face when it is not the proxy head and has no landmark embedding.
Result<ArkitMapping> arkitMappingFor(const FaceModel& face);

// One frame (56 motion columns) as the 61 values of a row. The documented mapping:
// JawOpen = jaw opening / 0.35 rad; MouthSmileLeft/Right = smile / 1.5, MouthFrownLeft/Right
// = -smile; BrowInnerUp, BrowOuterUpLeft/Right = brow raise / 1.2, BrowDownLeft/Right = -brow
// raise / 1.2; EyeBlinkLeft/Right = blink / 1.5; MouthPressLeft/Right = lip press;
// MouthLowerDownLeft/Right = mouth open, MouthClose = -mouth open; each clamped to [0, 1], the
// rest 0. HeadYaw/Pitch/Roll: the head rotation's Euler angles (EulerAngles: pitch > 0 nods
// down, yaw > 0 turns to the subject's left, roll > 0 tilts to the left shoulder); eyes 0.
std::array<float, kLiveLinkValues> liveLinkValues(const float* frame, const ArkitMapping& mapping);

// The whole take as CSV text. Value error naming `name` for an empty or non-finite motion.
Result<std::string> toLiveLinkCsv(const MotionSequence& motion, const ArkitMapping& mapping,
                                  const std::string& name);
// Fits the mapping for `face` and writes `path` atomically.
Status writeLiveLinkCsv(const std::string& path, const MotionSequence& motion,
                        const FaceModel& face);

}  // namespace ls
