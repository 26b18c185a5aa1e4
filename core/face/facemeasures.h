#pragma once

#include <vector>

#include "core/base/result.h"
#include "core/face/facemodel.h"
#include "core/motion/motionsequence.h"

namespace ls {

// The 68 posed landmark positions of every frame: frames x (68 x 3), row t = landmarks of
// frame t flattened (x0 y0 z0 x1 ...). NotFound when the model has no landmarks.
Result<Eigen::MatrixXf> landmarkSeries(const FaceModel& face, const MotionSequence& motion);

// Lip curvature of one frame from its 68 landmarks (68 x 3, metres) in the head's own frame
// (lipCurvatureSeries poses each frame with the global rotation zeroed, so a nod does not
// change it). Positive when the mouth
// corners sit above the line through the upper and lower lip mid-points' mean height (a smile),
// negative for a frown; normalised by the mouth width so it is scale free. The formula is
// documented in docs/face.md.
double lipCurvature(const Vertices& landmarks68);

// Lip curvature per frame. NotFound when the model has no landmarks.
Result<std::vector<double>> lipCurvatureSeries(const FaceModel& face, const MotionSequence& motion);

// The nod signal: head pitch per frame in radians (positive = head down), and its velocity in
// radians per second (central differences, one-sided at the ends).
std::vector<double> nodSeries(const MotionSequence& motion);
std::vector<double> nodVelocitySeries(const MotionSequence& motion);

}  // namespace ls
