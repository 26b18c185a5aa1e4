#pragma once

// JSON pieces of a track state shared by the project file and the exports' provenance.
#include <vector>

#include "core/base/json.h"
#include "core/motion/adjustment.h"
#include "core/types/tokentrack.h"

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

// The steering of a track for provenance: {"intents": [names], "windows": [[strengths] per
// window]}, or null when no window is steered.
inline Json steeringJson(const std::vector<std::array<double, kIntents>>& perWindow) {
    bool steered = false;
    Json windows = Json::array();
    for (const auto& s : perWindow) {
        windows.push_back(std::vector<double>(s.begin(), s.end()));
        for (double v : s)
            steered = steered || v != 0.0;
    }
    if (!steered)
        return Json();
    return {{"intents", std::vector<std::string>(kIntentNames, kIntentNames + kIntents)},
            {"windows", windows}};
}

}  // namespace ls
