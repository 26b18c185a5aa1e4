#pragma once

#include <cstdint>
#include <string>

#include "core/base/image.h"

namespace ls {

// A small rasteriser for the inspector's report plots: filled rectangles, lines, dots and a
// 3x5 pixel font (digits, upper-case letters and a few signs; scaled by an integer factor).
// Coordinates in pixels, origin top left; everything is clipped to the image.
class PlotCanvas final {
public:
    struct Colour {
        uint8_t r = 0, g = 0, b = 0;
    };
    PlotCanvas(int width, int height, Colour background);

    void fillRect(int x, int y, int w, int h, Colour c);
    void line(int x0, int y0, int x1, int y1, Colour c);
    void dot(int cx, int cy, int radius, Colour c);
    // Text in the 3x5 font, `scale` pixels per font pixel; lower-case is drawn as upper-case,
    // unknown characters as blanks. Returns the width drawn.
    int text(int x, int y, const std::string& s, Colour c, int scale = 1);
    static int textWidth(const std::string& s, int scale = 1);
    // Copies `image` with its top left at (x, y).
    void blit(const RgbaImage& image, int x, int y);

    const RgbaImage& image() const { return m_image; }

    // A distinct colour per code (golden-angle hue walk, as the studio palette).
    static Colour codeColour(int code);
    // Viridis-like map of v in [0, 1].
    static Colour heat(double v);

private:
    void set(int x, int y, Colour c);
    RgbaImage m_image;
};

}  // namespace ls
