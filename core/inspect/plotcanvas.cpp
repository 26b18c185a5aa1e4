#include "core/inspect/plotcanvas.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

namespace ls {

namespace {

// 3x5 glyphs, one row of 3 bits per entry (bit 2 = left column), top row first.
const uint8_t* glyph(char ch) {
    static const uint8_t digits[10][5] = {
        {7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {7, 1, 7, 4, 7}, {7, 1, 7, 1, 7}, {5, 5, 7, 1, 1},
        {7, 4, 7, 1, 7}, {7, 4, 7, 5, 7}, {7, 1, 1, 1, 1}, {7, 5, 7, 5, 7}, {7, 5, 7, 1, 7}};
    static const uint8_t letters[26][5] = {
        {2, 5, 7, 5, 5}, {6, 5, 6, 5, 6}, {3, 4, 4, 4, 3}, {6, 5, 5, 5, 6}, {7, 4, 6, 4, 7},
        {7, 4, 6, 4, 4}, {3, 4, 5, 5, 3}, {5, 5, 7, 5, 5}, {7, 2, 2, 2, 7}, {1, 1, 1, 5, 2},
        {5, 5, 6, 5, 5}, {4, 4, 4, 4, 7}, {5, 7, 7, 5, 5}, {6, 5, 5, 5, 5}, {2, 5, 5, 5, 2},
        {6, 5, 6, 4, 4}, {2, 5, 5, 6, 3}, {6, 5, 6, 5, 5}, {3, 4, 2, 1, 6}, {7, 2, 2, 2, 2},
        {5, 5, 5, 5, 7}, {5, 5, 5, 5, 2}, {5, 5, 7, 7, 5}, {5, 5, 2, 5, 5}, {5, 5, 2, 2, 2},
        {7, 1, 2, 4, 7}};
    static const uint8_t dot[5] = {0, 0, 0, 0, 2}, minus[5] = {0, 0, 7, 0, 0},
                         percent[5] = {5, 1, 2, 4, 5}, colon[5] = {0, 2, 0, 2, 0},
                         slash[5] = {1, 1, 2, 4, 4}, plus[5] = {0, 2, 7, 2, 0},
                         open[5] = {1, 2, 2, 2, 1}, close[5] = {4, 2, 2, 2, 4},
                         equals[5] = {0, 7, 0, 7, 0}, underscore[5] = {0, 0, 0, 0, 7};
    if (ch >= '0' && ch <= '9')
        return digits[ch - '0'];
    const char up = char(std::toupper(static_cast<unsigned char>(ch)));
    if (up >= 'A' && up <= 'Z')
        return letters[up - 'A'];
    switch (ch) {
        case '.':
            return dot;
        case '-':
            return minus;
        case '%':
            return percent;
        case ':':
            return colon;
        case '/':
            return slash;
        case '+':
            return plus;
        case '(':
            return open;
        case ')':
            return close;
        case '=':
            return equals;
        case '_':
            return underscore;
        default:
            return nullptr;
    }
}

}  // namespace

PlotCanvas::PlotCanvas(int width, int height, Colour background) {
    m_image.width = std::max(width, 1);
    m_image.height = std::max(height, 1);
    m_image.pixels.resize(size_t(m_image.width) * size_t(m_image.height) * 4);
    fillRect(0, 0, m_image.width, m_image.height, background);
}

void PlotCanvas::set(int x, int y, Colour c) {
    if (x < 0 || y < 0 || x >= m_image.width || y >= m_image.height)
        return;
    uint8_t* p = &m_image.pixels[(size_t(y) * size_t(m_image.width) + size_t(x)) * 4];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
    p[3] = 255;
}

void PlotCanvas::fillRect(int x, int y, int w, int h, Colour c) {
    const int x0 = std::max(x, 0), y0 = std::max(y, 0);
    const int x1 = std::min(x + w, m_image.width), y1 = std::min(y + h, m_image.height);
    for (int yy = y0; yy < y1; ++yy)
        for (int xx = x0; xx < x1; ++xx)
            set(xx, yy, c);
}

void PlotCanvas::line(int x0, int y0, int x1, int y1, Colour c) {
    const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
    const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
    int err = dx + dy;
    for (int guard = 0; guard < 100000; ++guard) {
        set(x0, y0, c);
        if (x0 == x1 && y0 == y1)
            break;
        const int e2 = 2 * err;
        if (e2 >= dy) {
            err += dy;
            x0 += sx;
        }
        if (e2 <= dx) {
            err += dx;
            y0 += sy;
        }
    }
}

void PlotCanvas::dot(int cx, int cy, int radius, Colour c) {
    for (int y = -radius; y <= radius; ++y)
        for (int x = -radius; x <= radius; ++x)
            if (x * x + y * y <= radius * radius + radius)
                set(cx + x, cy + y, c);
}

int PlotCanvas::textWidth(const std::string& s, int scale) {
    return s.empty() ? 0 : int(s.size()) * 4 * scale - scale;
}

int PlotCanvas::text(int x, int y, const std::string& s, Colour c, int scale) {
    int at = x;
    for (char ch : s) {
        if (const uint8_t* g = glyph(ch))
            for (int row = 0; row < 5; ++row)
                for (int col = 0; col < 3; ++col)
                    if (g[row] & (4 >> col))
                        fillRect(at + col * scale, y + row * scale, scale, scale, c);
        at += 4 * scale;
    }
    return at - x - scale;
}

void PlotCanvas::blit(const RgbaImage& image, int x, int y) {
    for (int yy = 0; yy < image.height; ++yy)
        for (int xx = 0; xx < image.width; ++xx) {
            const uint8_t* p = &image.pixels[(size_t(yy) * size_t(image.width) + size_t(xx)) * 4];
            set(x + xx, y + yy, {p[0], p[1], p[2]});
        }
}

PlotCanvas::Colour PlotCanvas::codeColour(int code) {
    // HSV with the golden-angle hue walk and three value levels.
    const double h = std::fmod(code * 137.508, 360.0) / 60.0;
    const double s = 0.55, v = 0.70 + 0.12 * (code % 3);
    const double c = v * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = v - c;
    double r = 0, g = 0, b = 0;
    switch (int(h)) {
        case 0:
            r = c, g = x;
            break;
        case 1:
            r = x, g = c;
            break;
        case 2:
            g = c, b = x;
            break;
        case 3:
            g = x, b = c;
            break;
        case 4:
            r = x, b = c;
            break;
        default:
            r = c, b = x;
            break;
    }
    auto to8 = [](double u) { return uint8_t(std::clamp(std::lround(u * 255.0), 0L, 255L)); };
    return {to8(r + m), to8(g + m), to8(b + m)};
}

PlotCanvas::Colour PlotCanvas::heat(double v) {
    // Viridis at five stops, linearly interpolated.
    static const double stops[5][3] = {
        {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
    const double t = std::clamp(v, 0.0, 1.0) * 4.0;
    const int i = std::min(int(t), 3);
    const double f = t - i;
    auto mix = [&](int ch) {
        return uint8_t(std::lround(stops[i][ch] * (1 - f) + stops[i + 1][ch] * f));
    };
    return {mix(0), mix(1), mix(2)};
}

}  // namespace ls
