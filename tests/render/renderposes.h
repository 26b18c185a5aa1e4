#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "core/motion/motionsequence.h"

namespace ls::test {

// The poses of the docs images and the render baselines.
struct NamedPose {
    std::string name;
    std::vector<float> frame;  // 56 values
};

inline std::vector<NamedPose> docPoses() {
    auto make = [](const std::string& name) {
        return NamedPose{name, std::vector<float>(kMotionDims, 0.0f)};
    };
    std::vector<NamedPose> poses;
    poses.push_back(make("neutral"));
    NamedPose smile = make("smile");
    smile.frame[1] = 1.5f;
    poses.push_back(smile);
    NamedPose open = make("mouth-open");
    open.frame[0] = 1.0f;
    open.frame[kJawOffset] = 0.20f;
    poses.push_back(open);
    NamedPose brow = make("brow-raise");
    brow.frame[2] = 1.2f;
    poses.push_back(brow);
    NamedPose nod = make("nod");
    nod.frame[kRotationOffset] = 0.25f;  // pitch down
    poses.push_back(nod);
    return poses;
}

}  // namespace ls::test
