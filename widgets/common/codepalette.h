#pragma once

#include <QColor>

namespace ls::widgets {

// The fixed perceptual palette of codebook entries (STUDIO.md, "Look"): the same code has the
// same colour everywhere (timeline, heatmap, inspector, plots). Code k gets OKLCH hue
// k * 137.508 degrees (the golden angle, so neighbouring ids differ strongly), one of three
// lightness levels (0.58, 0.68, 0.78 by k mod 3, offset every 3 * 7 codes) and chroma 0.11
// (reduced where sRGB cannot show it). Deterministic: no state, no seed. code < 0 (no token
// yet) gives a neutral grey.
QColor codeColour(int code);

// Black or white, whichever reads better on codeColour(code).
QColor codeTextColour(int code);

// A sequential colour map for probabilities in [0, 1] (viridis: dark blue to yellow, monotone
// in lightness); values outside are clamped.
QColor heatColour(double value);

// The OKLab lightness (0..1) of an sRGB colour: what codeTextColour and the tests use.
double perceptualLightness(const QColor& colour);

}  // namespace ls::widgets
