#pragma once

#include <array>
#include <cstdint>

#include "core/base/image.h"
#include "core/base/result.h"
#include "core/media/videoreader.h"

namespace ls {

// An RGBA fill colour.
using Rgba8 = std::array<uint8_t, 4>;
inline constexpr Rgba8 kLetterboxFill{0, 0, 0, 255};

// A pixel rectangle: columns [x, x + width), rows [y, y + height).
struct PixelRect {
    int x = 0, y = 0, width = 0, height = 0;
    bool operator==(const PixelRect& o) const {
        return x == o.x && y == o.y && width == o.width && height == o.height;
    }
};

// Where a picture of sourceWidth x sourceHeight lands when scaled to fit inside a box of
// boxWidth x boxHeight keeping its aspect ratio, centred (the rest of the box is bars).
// Empty rect when any size is <= 0.
PixelRect letterboxRect(int sourceWidth, int sourceHeight, int boxWidth, int boxHeight);

// The side-by-side export frame: the speaker video on the left in a panel as tall as the
// listener render and as wide as the speaker's aspect ratio asks (rounded to even, clamped
// to [16, 4 x height]; a wider or taller video is letterboxed inside it), the listener render
// on the right at its own size.
struct SideBySideLayout {
    int width = 0;  // speakerPanel.width + listener.width
    int height = 0;
    PixelRect speakerPanel;    // the left panel
    PixelRect speakerContent;  // where the speaker picture lands inside it (bars around)
    PixelRect listener;        // the right panel
};
SideBySideLayout sideBySideLayout(int speakerWidth, int speakerHeight, int listenerWidth,
                                  int listenerHeight);

// Packed RGB (VideoFrame::rgb) to RGBA with alpha 255.
RgbaImage toRgba(const VideoFrame& frame);

// Scales `source` (bilinear) to fit inside width x height, centred on `fill`.
// InvalidArgument for an empty source or a non-positive size.
Result<RgbaImage> letterbox(const RgbaImage& source, int width, int height,
                            Rgba8 fill = kLetterboxFill);

// Composes one side-by-side frame: `speaker` letterboxed into layout.speakerPanel (pass
// nullptr for a blank panel, e.g. before the video starts) and `listener` copied into
// layout.listener. InvalidArgument when the listener image is not layout.listener's size.
Result<RgbaImage> composeSideBySide(const VideoFrame* speaker, const RgbaImage& listener,
                                    const SideBySideLayout& layout, Rgba8 fill = kLetterboxFill);

}  // namespace ls
