#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/base/image.h"
#include "core/base/result.h"

namespace ls {

// A minimal line chart rasteriser for report figures (no plotting library in the stack): axes
// with tick labels, any number of panels side by side, one polyline per series, a legend, text
// in a built-in 5x7 pixel font (upper case, digits, a few symbols).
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

// Renders the panels left to right into an RGBA image of about `panelWidth` x `height` each.
RgbaImage renderLinePlot(const std::vector<PlotPanel>& panels, int panelWidth = 480,
                         int height = 360);

// Writes an RGBA image as an 8-bit RGBA PNG (zlib-compressed). Io error naming the file.
Status writePlotPng(const std::string& path, const RgbaImage& image);

// The same panels as a standalone SVG document (vector, with real text).
std::string linePlotSvg(const std::vector<PlotPanel>& panels, int panelWidth = 480,
                        int height = 360);

}  // namespace ls
