#include "core/eval/lineplot.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "core/base/fileio.h"

namespace ls {

namespace {

// 5x7 glyphs, one string of 7 rows x 5 columns ('#' = ink) per character.
const std::map<char, const char*>& font() {
    static const std::map<char, const char*> f = {
        {'0', " ### #   ##  ### # ###  ##   # ### "}, {'1', "  #   ##    #    #    #    #   ### "},
        {'2', " ### #   #    #   #   #   #   #####"}, {'3', "#####   #   #     #     ##   # ### "},
        {'4', "   #   ##  # # #  # #####   #    # "}, {'5', "######    ####     #    ##   # ### "},
        {'6', "  ##  #   #    #### #   ##   # ### "}, {'7', "#####    #   #   #   #    #    #   "},
        {'8', " ### #   ##   # ### #   ##   # ### "}, {'9', " ### #   ##   # ####    #   #  ##  "},
        {'A', " ### #   ##   #######   ##   ##   #"}, {'B', "#### #   ##   ##### #   ##   ##### "},
        {'C', " ### #   ##    #    #    #   # ### "}, {'D', "###  #  # #   ##   ##   ##  # ###  "},
        {'E', "######    #    #### #    #    #####"}, {'F', "######    #    #### #    #    #    "},
        {'G', " ### #   ##    # ####   ##   # ####"}, {'H', "#   ##   ##   #######   ##   ##   #"},
        {'I', " ###   #    #    #    #    #   ### "}, {'J', "  ###   #    #    #    # #  #  ##  "},
        {'K', "#   ##  # # #  ##   # #  #  # #   #"}, {'L', "#    #    #    #    #    #    #####"},
        {'M', "#   ### ### # ##   ##   ##   ##   #"}, {'N', "#   ##   ###  ## # ##  ###   ##   #"},
        {'O', " ### #   ##   ##   ##   ##   # ### "}, {'P', "#### #   ##   ##### #    #    #    "},
        {'Q', " ### #   ##   ##   ## # ##  #  ## #"}, {'R', "#### #   ##   ##### # #  #  # #   #"},
        {'S', " #####    #     ###     #    ##### "}, {'T', "#####  #    #    #    #    #    #  "},
        {'U', "#   ##   ##   ##   ##   ##   # ### "}, {'V', "#   ##   ##   ##   ##   # # #   #  "},
        {'W', "#   ##   ##   ## # ## # ## # # # # "}, {'X', "#   ##   # # #   #   # # #   ##   #"},
        {'Y', "#   ##   ##   # # #   #    #    #  "}, {'Z', "#####    #   #   #   #   #    #####"},
        {'-', "               #####               "}, {'.', "                          ##   ##  "},
        {'(', "   #   #   #    #    #     #     # "}, {')', " #     #     #    #    #   #   #   "},
        {':', "      ##   ##        ##   ##       "}, {'/', "    #    #   #   #   #   #    #    "},
        {'=', "          #####     #####          "}, {'+', "       #    #  #####  #    #       "},
        {'>', " #     #     #     #   #   #   #   "}, {'|', "  #    #    #    #    #    #    #  "},
    };
    return f;
}

struct Canvas {
    RgbaImage img;
    Canvas(int w, int h) {
        img.width = w;
        img.height = h;
        img.pixels.assign(size_t(w) * size_t(h) * 4, 255);
    }
    void set(int x, int y, std::array<uint8_t, 3> c) {
        if (x < 0 || y < 0 || x >= img.width || y >= img.height)
            return;
        uint8_t* p = img.pixels.data() + (size_t(y) * size_t(img.width) + size_t(x)) * 4;
        p[0] = c[0];
        p[1] = c[1];
        p[2] = c[2];
        p[3] = 255;
    }
    void line(double x0, double y0, double x1, double y1, std::array<uint8_t, 3> c, int thick = 1) {
        const int steps = int(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0))) + 1;
        for (int i = 0; i <= steps; ++i) {
            const double t = double(i) / steps;
            const int x = int(std::lround(x0 + t * (x1 - x0))),
                      y = int(std::lround(y0 + t * (y1 - y0)));
            for (int dx = 0; dx < thick; ++dx)
                for (int dy = 0; dy < thick; ++dy)
                    set(x + dx - thick / 2, y + dy - thick / 2, c);
        }
    }
    // Text at (x, y) = top-left, scale 1 or 2; returns the width drawn.
    int text(int x, int y, const std::string& s, std::array<uint8_t, 3> c, int scale = 1) {
        int cx = x;
        for (char ch : s) {
            const char u = char(std::toupper(static_cast<unsigned char>(ch)));
            const auto it = font().find(u);
            if (it != font().end()) {
                const std::string g = it->second;
                for (int r = 0; r < 7; ++r)
                    for (int col = 0; col < 5; ++col) {
                        const size_t idx = size_t(r * 5 + col);
                        if (idx < g.size() && g[idx] == '#')
                            for (int a = 0; a < scale; ++a)
                                for (int b = 0; b < scale; ++b)
                                    set(cx + col * scale + a, y + r * scale + b, c);
                    }
            }
            cx += 6 * scale;
        }
        return cx - x;
    }
};

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2g", v);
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

// Panel `index`'s plot area (pixels) and its data-to-pixel scales; shared by the PNG and the SVG.
struct PanelFrame {
    int x0, x1, y0, y1;
    Range r;
    int n;  // points along x (at least 2)
    PanelFrame(const PlotPanel& p, size_t index, int panelWidth, int height)
        : x0(int(index) * panelWidth + kLeft),
          x1(int(index) * panelWidth + panelWidth - kRight),
          y0(kTop),
          y1(height - kBottom),
          r(yRange(p)),
          n(std::max(r.n, 2)) {}
    double px(double i) const { return x0 + (x1 - x0) * i / double(n - 1); }
    double py(double v) const { return y1 - (y1 - y0) * (v - r.lo) / (r.hi - r.lo); }
};

}  // namespace

RgbaImage renderLinePlot(const std::vector<PlotPanel>& panels, int panelWidth, int height) {
    Canvas c(std::max(1, int(panels.size())) * panelWidth, height);
    const std::array<uint8_t, 3> ink{0, 0, 0}, grid{220, 220, 220};
    for (size_t pi = 0; pi < panels.size(); ++pi) {
        const PlotPanel& p = panels[pi];
        const PanelFrame f(p, pi, panelWidth, height);
        const int x0 = f.x0, x1 = f.x1, y0 = f.y0, y1 = f.y1, n = f.n;
        const Range& r = f.r;
        auto px = [&f](double i) { return f.px(i); };
        auto py = [&f](double v) { return f.py(v); };
        for (int k = 0; k <= 4; ++k) {
            const double v = r.lo + (r.hi - r.lo) * k / 4.0;
            c.line(x0, py(v), x1, py(v), grid);
            const std::string s = number(v);
            c.text(x0 - 6 - int(s.size()) * 6, int(py(v)) - 3, s, ink);
        }
        for (int k = 0; k <= 6; ++k) {
            const double i = (n - 1) * k / 6.0;
            c.line(px(i), y1, px(i), y1 + 4, ink);
            const std::string s = number(std::round(i));
            c.text(int(px(i)) - int(s.size()) * 3, y1 + 8, s, ink);
        }
        if (r.lo < 0 && r.hi > 0)
            c.line(x0, py(0), x1, py(0), {150, 150, 150});
        c.line(x0, y0, x0, y1, ink);
        c.line(x0, y1, x1, y1, ink);
        c.text(x0, 8, p.title, ink, 2);
        c.text((x0 + x1) / 2 - int(p.xLabel.size()) * 3, y1 + 22, p.xLabel, ink);
        int legendY = y0 + 6;
        for (const PlotSeries& s : p.series) {
            for (size_t i = 1; i < s.y.size(); ++i)
                if (std::isfinite(s.y[i - 1]) && std::isfinite(s.y[i]))
                    c.line(px(double(i - 1)), py(s.y[i - 1]), px(double(i)), py(s.y[i]), s.color,
                           2);
            c.line(x1 - 110, legendY + 3, x1 - 90, legendY + 3, s.color, 2);
            c.text(x1 - 84, legendY, s.label, ink);
            legendY += 12;
        }
    }
    return c.img;
}

Status writePlotPng(const std::string& path, const RgbaImage& image) {
    if (image.width <= 0 || image.height <= 0 ||
        image.pixels.size() != size_t(image.width) * size_t(image.height) * 4)
        return makeError(ErrorCode::InvalidArgument, path + ": empty or inconsistent image");
    std::vector<uint8_t> raw;
    raw.reserve(size_t(image.height) * (size_t(image.width) * 4 + 1));
    for (int y = 0; y < image.height; ++y) {
        raw.push_back(0);  // filter: none
        const uint8_t* row = image.pixels.data() + size_t(y) * size_t(image.width) * 4;
        raw.insert(raw.end(), row, row + size_t(image.width) * 4);
    }
    uLongf packedSize = compressBound(uLong(raw.size()));
    std::vector<uint8_t> packed(packedSize);
    if (compress2(packed.data(), &packedSize, raw.data(), uLong(raw.size()), 6) != Z_OK)
        return makeError(ErrorCode::Io, path + ": compressing the PNG failed");
    packed.resize(packedSize);
    std::string out = "\x89PNG\r\n\x1a\n";
    auto be32 = [](std::string& s, uint32_t v) {
        for (int i = 3; i >= 0; --i)
            s.push_back(char((v >> (8 * i)) & 0xff));
    };
    auto chunk = [&](const char* type, const std::string& data) {
        be32(out, uint32_t(data.size()));
        std::string body = std::string(type, 4) + data;
        out += body;
        be32(out,
             uint32_t(crc32(0, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size()))));
    };
    std::string ihdr;
    be32(ihdr, uint32_t(image.width));
    be32(ihdr, uint32_t(image.height));
    ihdr += std::string("\x08\x06\x00\x00\x00", 5);  // 8-bit RGBA, deflate, no filter, no interlace
    chunk("IHDR", ihdr);
    chunk("IDAT", std::string(packed.begin(), packed.end()));
    chunk("IEND", "");
    return writeFileAtomic(path, out);
}

std::string linePlotSvg(const std::vector<PlotPanel>& panels, int panelWidth, int height) {
    std::ostringstream s;
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << panels.size() * size_t(panelWidth)
      << "\" height=\"" << height << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    for (size_t pi = 0; pi < panels.size(); ++pi) {
        const PlotPanel& p = panels[pi];
        const PanelFrame f(p, pi, panelWidth, height);
        const int x0 = f.x0, x1 = f.x1, y0 = f.y0, y1 = f.y1, n = f.n;
        const Range& r = f.r;
        auto px = [&f](double i) { return f.px(i); };
        auto py = [&f](double v) { return f.py(v); };
        for (int k = 0; k <= 4; ++k) {
            const double v = r.lo + (r.hi - r.lo) * k / 4.0;
            s << "<line x1=\"" << x0 << "\" y1=\"" << py(v) << "\" x2=\"" << x1 << "\" y2=\""
              << py(v) << "\" stroke=\"#ddd\"/><text x=\"" << x0 - 4 << "\" y=\"" << py(v) + 4
              << "\" text-anchor=\"end\">" << number(v) << "</text>\n";
        }
        for (int k = 0; k <= 6; ++k) {
            const double i = (n - 1) * k / 6.0;
            s << "<text x=\"" << px(i) << "\" y=\"" << y1 + 16 << "\" text-anchor=\"middle\">"
              << number(std::round(i)) << "</text>\n";
        }
        s << "<polyline points=\"" << x0 << "," << y0 << " " << x0 << "," << y1 << " " << x1 << ","
          << y1 << "\" fill=\"none\" stroke=\"black\"/>\n";
        s << "<text x=\"" << x0 << "\" y=\"18\" font-size=\"14\">" << p.title << "</text>\n";
        s << "<text x=\"" << (x0 + x1) / 2 << "\" y=\"" << height - 8
          << "\" text-anchor=\"middle\">" << p.xLabel << "</text>\n";
        int legendY = y0 + 10;
        for (const PlotSeries& ser : p.series) {
            char color[8];
            std::snprintf(color, sizeof color, "#%02x%02x%02x", ser.color[0], ser.color[1],
                          ser.color[2]);
            s << "<polyline fill=\"none\" stroke-width=\"2\" stroke=\"" << color << "\" points=\"";
            for (size_t i = 0; i < ser.y.size(); ++i)
                if (std::isfinite(ser.y[i]))
                    s << px(double(i)) << "," << py(ser.y[i]) << " ";
            s << "\"/>\n<line x1=\"" << x1 - 110 << "\" y1=\"" << legendY - 4 << "\" x2=\""
              << x1 - 90 << "\" y2=\"" << legendY - 4 << "\" stroke-width=\"2\" stroke=\"" << color
              << "\"/><text x=\"" << x1 - 84 << "\" y=\"" << legendY << "\">" << ser.label
              << "</text>\n";
            legendY += 14;
        }
    }
    s << "</svg>\n";
    return s.str();
}

}  // namespace ls
