#pragma once

#include <QImage>

#include <algorithm>

#include "core/base/image.h"

namespace ls::widgets {

// An opaque QImage (Format_RGB32) copy of an RgbaImage (a render or a thumbnail); null when the
// image's size and pixel buffer disagree.
inline QImage toQImage(const RgbaImage& image) {
    if (image.width <= 0 || image.height <= 0 ||
        image.pixels.size() != size_t(image.width) * size_t(image.height) * 4)
        return {};
    QImage out(image.width, image.height, QImage::Format_RGBA8888);
    for (int y = 0; y < image.height; ++y)
        std::copy_n(image.pixels.data() + size_t(y) * size_t(image.width) * 4, image.width * 4,
                    out.scanLine(y));
    return out.convertToFormat(QImage::Format_RGB32);
}

}  // namespace ls::widgets
