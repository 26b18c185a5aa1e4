#pragma once

// JSON pieces of a track state shared by the project file and the exports' provenance.
#include <vector>

#include "core/base/json.h"
#include "core/motion/adjustment.h"

namespace ls {

inline Json adjustmentsJson(const std::vector<MotionAdjustment>& adjustments) {
    Json out = Json::array();
    for (const MotionAdjustment& a : adjustments)
        out.push_back({{"begin_frame", a.begin},
                       {"end_frame", a.end},
                       {"expression_gain", a.expressionGain},
                       {"rotation_gain", a.rotationGain},
                       {"smoothing_frames", a.smoothingFrames},
                       {"edge_frames", a.edgeFrames}});
    return out;
}

}  // namespace ls
