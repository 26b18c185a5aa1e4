#pragma once

// The sizes every layer agrees on: a motion frame's columns (as in the released L2L data), the
// audio features per motion frame, the frame rate and the token window.

namespace ls {

inline constexpr int kMotionDims = 56;          // columns of one motion frame
inline constexpr int kExpressionDims = 50;      // FLAME expression coefficients, 0:50
inline constexpr int kRotationOffset = 50;      // global head rotation, axis-angle (rad), 50:53
inline constexpr int kJawOffset = 53;           // jaw rotation, axis-angle (rad), 53:56
inline constexpr double kDefaultFps = 30.0;     // motion frames per second
inline constexpr int kAudioPerMotionFrame = 4;  // log-mel frames per motion frame (120 Hz)
inline constexpr int kMelBins = 128;            // log-mel bands per audio frame
inline constexpr int kWindowFrames = 8;         // w: motion frames per codebook token (one window)

}  // namespace ls
