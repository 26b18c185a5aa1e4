#include "widgets/common/codepalette.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace ls::widgets {
namespace {

double linearToSrgb(double c) {
    return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

double srgbToLinear(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// OKLab -> linear sRGB (Björn Ottosson's reference matrices).
std::array<double, 3> oklabToLinear(double L, double a, double b) {
    const double l = std::pow(L + 0.3963377774 * a + 0.2158037573 * b, 3);
    const double m = std::pow(L - 0.1055613458 * a - 0.0638541728 * b, 3);
    const double s = std::pow(L - 0.0894841775 * a - 1.2914855480 * b, 3);
    return {4.0767416621 * l - 3.3077115913 * m + 0.2309699292 * s,
            -1.2684380046 * l + 2.6097574011 * m - 0.3413193965 * s,
            -0.0041960863 * l - 0.7034186147 * m + 1.7076147010 * s};
}

QColor oklch(double L, double chroma, double hueDegrees) {
    const double h = hueDegrees * M_PI / 180.0;
    // Lower the chroma until the colour fits sRGB, so the lightness (what the eye ranks) holds.
    for (double c = chroma; c >= 0.0; c -= 0.005) {
        const auto rgb = oklabToLinear(L, c * std::cos(h), c * std::sin(h));
        if (std::all_of(rgb.begin(), rgb.end(), [](double v) { return v >= 0.0 && v <= 1.0; })) {
            return QColor::fromRgbF(float(linearToSrgb(rgb[0])), float(linearToSrgb(rgb[1])),
                                    float(linearToSrgb(rgb[2])));
        }
    }
    const double g = linearToSrgb(std::clamp(L * L * L, 0.0, 1.0));
    return QColor::fromRgbF(float(g), float(g), float(g));
}

QColor computeCodeColour(int code) {
    static constexpr double kLightness[3] = {0.58, 0.68, 0.78};
    const int level = (code + code / 21) % 3;
    return oklch(kLightness[level], 0.11, std::fmod(code * 137.50776405, 360.0) + 25.0);
}

constexpr int kCached = 1024;

const std::vector<QRgb>& cachedColours() {
    static const std::vector<QRgb> table = [] {
        std::vector<QRgb> t(kCached);
        for (int k = 0; k < kCached; ++k)
            t[size_t(k)] = computeCodeColour(k).rgb();
        return t;
    }();
    return table;
}

}  // namespace

QColor codeColour(int code) {
    if (code < 0)
        return QColor(0x4a, 0x4d, 0x52);
    if (code < kCached)
        return QColor(cachedColours()[size_t(code)]);
    return computeCodeColour(code);
}

double perceptualLightness(const QColor& colour) {
    const double r = srgbToLinear(colour.redF()), g = srgbToLinear(colour.greenF()),
                 b = srgbToLinear(colour.blueF());
    const double l = std::cbrt(0.4122214708 * r + 0.5363325363 * g + 0.0514459929 * b);
    const double m = std::cbrt(0.2119034982 * r + 0.6806995451 * g + 0.1073969566 * b);
    const double s = std::cbrt(0.0883024619 * r + 0.2817188376 * g + 0.6299787005 * b);
    return 0.2104542553 * l + 0.7936177850 * m - 0.0040720468 * s;
}

QColor codeTextColour(int code) {
    return perceptualLightness(codeColour(code)) >= 0.64 ? QColor(0x14, 0x15, 0x17)
                                                         : QColor(0xf4, 0xf4, 0xf5);
}

QColor heatColour(double value) {
    // Viridis at nine stops, interpolated linearly.
    static constexpr unsigned char kStops[9][3] = {{68, 1, 84},    {71, 44, 122},  {59, 81, 139},
                                                   {44, 113, 142}, {33, 144, 141}, {39, 173, 129},
                                                   {92, 200, 99},  {170, 220, 50}, {253, 231, 37}};
    if (!std::isfinite(value))
        value = 0.0;
    const double t = std::clamp(value, 0.0, 1.0) * 8.0;
    const int i = std::min(7, int(t));
    const double f = t - i;
    auto mix = [&](int c) {
        return int(std::lround(kStops[i][c] + f * (kStops[i + 1][c] - kStops[i][c])));
    };
    return QColor(mix(0), mix(1), mix(2));
}

}  // namespace ls::widgets
