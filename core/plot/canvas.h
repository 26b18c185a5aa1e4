#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "core/base/image.h"

namespace ls {

// A drawing surface for report figures, on Cairo: antialiased lines, rectangles, dots and
// text (DejaVu Sans through fontconfig), as a raster image or as an SVG document from the same
// calls. Coordinates in pixels, origin top left; everything is clipped to the surface.
class PlotCanvas final {
public:
    struct Colour {
        uint8_t r = 0, g = 0, b = 0;
    };
    enum class Kind { Raster, Svg };
    enum class Align { Left, Centre, Right };

    PlotCanvas(int width, int height, Colour background, Kind kind = Kind::Raster);
    ~PlotCanvas();
    PlotCanvas(const PlotCanvas&) = delete;
    PlotCanvas& operator=(const PlotCanvas&) = delete;

    int width() const { return m_width; }
    int height() const { return m_height; }
    void fillRect(double x, double y, double w, double h, Colour c);
    void line(double x0, double y0, double x1, double y1, Colour c, double lineWidth = 1.0);
    void dot(double cx, double cy, double radius, Colour c);
    // A polyline through (x[i], y[i]); a non-finite y breaks it.
    void polyline(const double* x, const double* y, size_t count, Colour c, double lineWidth = 1.0);
    // UTF-8 text whose top is at `y`, `x` at its left, centre or right end (bytes of invalid
    // UTF-8 are drawn as '?'); `scale` 1 is the small label size (9 px), 2 a title. Returns the
    // width drawn.
    double text(double x, double y, const std::string& s, Colour c, int scale = 1,
                Align align = Align::Left);
    static double textWidth(const std::string& s, int scale = 1);
    // Copies `image` with its top left at (x, y).
    void blit(const RgbaImage& image, double x, double y);

    // The pixels drawn so far (Raster), or the surface rasterised (Svg, before svg()). Empty
    // when Cairo could not make a surface of this size (over 32767 pixels a side).
    RgbaImage image() const;
    // The SVG document (Svg canvases; ends the drawing: later calls draw nothing). Empty for a
    // raster canvas.
    std::string svg();

    // A distinct colour per code (golden-angle hue walk, as the studio palette).
    static Colour codeColour(int code);
    // Viridis-like map of v in [0, 1].
    static Colour heat(double v);

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    int m_width, m_height;
};

}  // namespace ls
