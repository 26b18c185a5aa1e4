#pragma once

#include <vector>

namespace ls {

// Zero-lag smoothing of the landmark tracks: a local polynomial (Savitzky-Golay) fit over a
// window of 2 * halfWindow + 1 frames centred on each frame. Symmetric, so it never delays a
// movement; a quadratic follows the turning point of a nod instead of flattening it (a 2.5 Hz
// nod keeps > 90% of its amplitude at 30 fps with the defaults) while frame-to-frame jitter
// drops to about half (the centre weight of a 9-point quadratic fit passes 0.26 of white noise
// power). Near the ends the window is cut and the fit is asymmetric.
struct SmoothingSettings {
    int halfWindow = 4;  // frames
    int order = 2;       // polynomial degree, 0..3
};

// Smooths a uniformly sampled series; returns a series of the same length. Series shorter
// than order + 2 samples are returned unchanged.
std::vector<double> smoothWithoutLag(const std::vector<double>& x,
                                     const SmoothingSettings& settings);

// Replaces the values of frames with valid[t] == false: between two valid frames by a cosine
// ease from one to the other (continuous, zero slope at both ends, no overshoot); before the
// first and after the last valid frame by holding the nearest valid value. Unchanged when no
// frame is valid. x and valid must have the same length.
void fillGaps(std::vector<double>& x, const std::vector<bool>& valid);

}  // namespace ls
