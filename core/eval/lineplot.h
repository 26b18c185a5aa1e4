#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/base/image.h"

namespace ls {

// Line charts for report figures (core/plot's canvas): axes with tick labels, any number of
// panels side by side, one polyline per series (non-finite values break it), a legend.
struct PlotSeries {
    std::string label;
    std::vector<double> y;  // y[i] at x = i
    std::array<uint8_t, 3> color{0, 0, 0};
};

struct PlotPanel {
    std::string title;
    std::string xLabel;
    std::vector<PlotSeries> series;
};

// Renders the panels left to right into an RGBA image, `panelWidth` x `height` each.
RgbaImage renderLinePlot(const std::vector<PlotPanel>& panels, int panelWidth = 480,
                         int height = 360);

// The same drawing as a standalone SVG document.
std::string linePlotSvg(const std::vector<PlotPanel>& panels, int panelWidth = 480,
                        int height = 360);

}  // namespace ls
