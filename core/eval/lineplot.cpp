#include "core/eval/lineplot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/plot/canvas.h"

namespace ls {

namespace {

using Colour = PlotCanvas::Colour;
using Align = PlotCanvas::Align;

std::string number(double v) {
    char buf[32];
    if (std::fabs(v) < 1e-12)
        return "0";
    if (std::fabs(v) >= 1 || std::fabs(v) < 0.01)
        std::snprintf(buf, sizeof buf, "%.3g", v);
    else
        std::snprintf(buf, sizeof buf, "%.2f", v);
    return buf;
}

struct Range {
    double lo = 0, hi = 1;
    int n = 0;
};

Range yRange(const PlotPanel& p) {
    Range r{1e300, -1e300, 0};
    for (const PlotSeries& s : p.series) {
        r.n = std::max(r.n, int(s.y.size()));
        for (double v : s.y)
            if (std::isfinite(v)) {
                r.lo = std::min(r.lo, v);
                r.hi = std::max(r.hi, v);
            }
    }
    if (r.lo > r.hi) {
        r.lo = 0;
        r.hi = 1;
    }
    if (r.hi - r.lo < 1e-9) {
        r.lo -= 0.5;
        r.hi += 0.5;
    }
    const double pad = 0.05 * (r.hi - r.lo);
    r.lo -= pad;
    r.hi += pad;
    return r;
}

constexpr int kLeft = 56, kRight = 16, kTop = 30, kBottom = 40;

void drawLinePlot(PlotCanvas& c, const std::vector<PlotPanel>& panels, int panelWidth, int height) {
    const Colour ink{0, 0, 0}, grid{220, 220, 220}, zero{150, 150, 150};
    for (size_t pi = 0; pi < panels.size(); ++pi) {
        const PlotPanel& p = panels[pi];
        const int x0 = int(pi) * panelWidth + kLeft,
                  x1 = int(pi) * panelWidth + panelWidth - kRight;
        const int y0 = kTop, y1 = height - kBottom;
        const Range r = yRange(p);
        const int n = std::max(r.n, 2);
        auto px = [&](double i) { return x0 + (x1 - x0) * i / double(n - 1); };
        auto py = [&](double v) { return y1 - (y1 - y0) * (v - r.lo) / (r.hi - r.lo); };
        for (int k = 0; k <= 4; ++k) {
            const double v = r.lo + (r.hi - r.lo) * k / 4.0;
            c.line(x0, std::round(py(v)), x1, std::round(py(v)), grid);
            c.text(x0 - 5, py(v) - 4, number(v), ink, 1, Align::Right);
        }
        for (int k = 0; k <= 6; ++k) {
            const double i = (n - 1) * k / 6.0;
            c.line(std::round(px(i)), y1, std::round(px(i)), y1 + 4, ink);
            c.text(px(i), y1 + 8, number(std::round(i)), ink, 1, Align::Centre);
        }
        if (r.lo < 0 && r.hi > 0)
            c.line(x0, std::round(py(0)), x1, std::round(py(0)), zero);
        c.line(x0, y0, x0, y1, ink);
        c.line(x0, y1, x1, y1, ink);
        c.text(x0, 8, p.title, ink, 2);
        c.text((x0 + x1) / 2.0, y1 + 22, p.xLabel, ink, 1, Align::Centre);
        double legendY = y0 + 6;
        for (const PlotSeries& s : p.series) {
            const Colour colour{s.color[0], s.color[1], s.color[2]};
            std::vector<double> xs(s.y.size()), ys(s.y.size());
            for (size_t i = 0; i < s.y.size(); ++i) {
                xs[i] = px(double(i));
                ys[i] = std::isfinite(s.y[i]) ? py(s.y[i]) : s.y[i];
            }
            c.polyline(xs.data(), ys.data(), xs.size(), colour, 2.0);
            c.line(x1 - 110, legendY + 4, x1 - 90, legendY + 4, colour, 2.0);
            c.text(x1 - 84, legendY, s.label, ink);
            legendY += 13;
        }
    }
}

}  // namespace

RgbaImage renderLinePlot(const std::vector<PlotPanel>& panels, int panelWidth, int height) {
    PlotCanvas c(std::max(1, int(panels.size())) * panelWidth, height, {255, 255, 255});
    drawLinePlot(c, panels, panelWidth, height);
    return c.image();
}

std::string linePlotSvg(const std::vector<PlotPanel>& panels, int panelWidth, int height) {
    PlotCanvas c(std::max(1, int(panels.size())) * panelWidth, height, {255, 255, 255},
                 PlotCanvas::Kind::Svg);
    drawLinePlot(c, panels, panelWidth, height);
    return c.svg();
}

}  // namespace ls
