#pragma once

// Test fixtures for tracking on real pixels: a photo warped by known similarity and
// perspective transforms, encoded to H.264 with core/media's VideoWriter.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/base/result.h"
#include "core/media/videoreader.h"

namespace ls::test {

// Where the astronaut photo lives (Debian's python3-skimage), or "" when it is not installed.
std::string astronautPhotoPath();

// One frame's known transform of the photo: rotation about the optical axis `roll` (radians,
// positive = clockwise on screen), a perspective turn about the vertical axis `yaw` (radians,
// the photo treated as a plane seen by a camera of focal `focal` pixels), then scale and shift.
struct Warp {
    double roll = 0, yaw = 0, scale = 1, dx = 0, dy = 0;
};

// Homography from photo pixels to output pixels: `centre` (photo pixels) lands on the output
// centre + (dx, dy).
Eigen::Matrix3d warpHomography(const Warp& warp, const Eigen::Vector2d& centre, int width,
                               int height, double focal);
Eigen::Vector2d applyHomography(const Eigen::Matrix3d& h, const Eigen::Vector2d& p);

// The photo resampled (bilinear) through `h` into a width x height frame; outside: grey.
VideoFrame warpImage(const VideoFrame& photo, const Eigen::Matrix3d& h, int width, int height);

// Encodes frames (all of one size) as an MP4 at `fps` (crf 18).
Status writeVideo(const std::string& path, const std::vector<VideoFrame>& frames, double fps);

}  // namespace ls::test
