#pragma once

#include <vector>

namespace ls::widgets {

// One candidate code of a window's distribution, as the timeline's tooltip, context menu and
// heatmap show it. A window's alternatives are given most probable first (e.g. the top 5 of
// Generator::distribution(k)).
struct TokenAlternative {
    int code = -1;
    float probability = 0.0f;  // in [0, 1]
};

using WindowAlternatives = std::vector<std::vector<TokenAlternative>>;  // [window][rank]

}  // namespace ls::widgets
