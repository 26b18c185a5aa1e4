#pragma once

#include "core/motion/motionsequence.h"

namespace ls {

// The reference's smoothing: a bilateral filter along time applied to each column separately.
// Weight of neighbour j for frame i: exp(-(i-j)^2 / (2 sigmaSpace^2)) *
// exp(-(x_i - x_j)^2 / (2 sigmaColor^2)) over a window of `diameter` frames, borders reflected
// (OpenCV's BORDER_REFLECT_101). Defaults: diameter 5, sigmas 20/20, as the reference.
struct BilateralParams {
    int diameter = 5;
    double sigmaColor = 20.0;
    double sigmaSpace = 20.0;
};

MotionMatrix bilateralSmooth(const MotionMatrix& motion, const BilateralParams& params = {});
MotionSequence bilateralSmooth(const MotionSequence& motion, const BilateralParams& params = {});

}  // namespace ls
