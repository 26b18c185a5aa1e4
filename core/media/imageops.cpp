#include "core/media/imageops.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

extern "C" {
#include <libswscale/swscale.h>
}

namespace ls {

namespace {

struct SwsDeleter {
    void operator()(SwsContext* context) const { sws_freeContext(context); }
};

// Scales packed pixels (RGB24 or RGBA) into a rectangle of `dst`; one cached context per
// thread.
void scaleInto(const uint8_t* pixels, int stride, AVPixelFormat format, int width, int height,
               RgbaImage& dst, const PixelRect& rect) {
    if (rect.width <= 0 || rect.height <= 0 || width <= 0 || height <= 0)
        return;
    thread_local std::unique_ptr<SwsContext, SwsDeleter> cached;
    SwsContext* sws =
        sws_getCachedContext(cached.release(), width, height, format, rect.width, rect.height,
                             AV_PIX_FMT_RGBA, SWS_BILINEAR, nullptr, nullptr, nullptr);
    cached.reset(sws);
    if (!sws)
        throw std::bad_alloc();
    const uint8_t* src[1] = {pixels};
    const int srcStride[1] = {stride};
    uint8_t* out[1] = {dst.pixels.data() +
                       (size_t(rect.y) * size_t(dst.width) + size_t(rect.x)) * 4};
    const int outStride[1] = {dst.width * 4};
    sws_scale(sws, src, srcStride, 0, height, out, outStride);
    // swscale leaves alpha as the source has it (RGB24: 255).
}

RgbaImage filled(int width, int height, Rgba8 fill) {
    RgbaImage image;
    image.width = width;
    image.height = height;
    image.pixels.resize(size_t(width) * size_t(height) * 4);
    for (size_t i = 0; i < image.pixels.size(); i += 4)
        std::memcpy(image.pixels.data() + i, fill.data(), 4);
    return image;
}

}  // namespace

PixelRect letterboxRect(int sourceWidth, int sourceHeight, int boxWidth, int boxHeight) {
    if (sourceWidth <= 0 || sourceHeight <= 0 || boxWidth <= 0 || boxHeight <= 0)
        return {};
    const double scale = std::min(double(boxWidth) / sourceWidth, double(boxHeight) / sourceHeight);
    PixelRect r;
    r.width = std::clamp(int(std::lround(sourceWidth * scale)), 1, boxWidth);
    r.height = std::clamp(int(std::lround(sourceHeight * scale)), 1, boxHeight);
    r.x = (boxWidth - r.width) / 2;
    r.y = (boxHeight - r.height) / 2;
    return r;
}

SideBySideLayout sideBySideLayout(int speakerWidth, int speakerHeight, int listenerWidth,
                                  int listenerHeight) {
    SideBySideLayout layout;
    if (listenerWidth <= 0 || listenerHeight <= 0)
        return layout;
    int panel = listenerHeight;
    if (speakerWidth > 0 && speakerHeight > 0)
        panel = int(std::lround(double(speakerWidth) * listenerHeight / speakerHeight));
    panel = std::clamp(panel + (panel & 1), 16, 4 * listenerHeight);
    layout.width = panel + listenerWidth;
    layout.height = listenerHeight;
    layout.speakerPanel = {0, 0, panel, listenerHeight};
    layout.speakerContent = letterboxRect(speakerWidth, speakerHeight, panel, listenerHeight);
    layout.listener = {panel, 0, listenerWidth, listenerHeight};
    return layout;
}

RgbaImage toRgba(const VideoFrame& frame) {
    RgbaImage image;
    image.width = frame.width;
    image.height = frame.height;
    const size_t n = size_t(std::max(0, frame.width)) * size_t(std::max(0, frame.height));
    if (frame.rgb.size() < n * 3)
        return RgbaImage{};
    image.pixels.resize(n * 4);
    for (size_t i = 0; i < n; ++i) {
        image.pixels[4 * i] = frame.rgb[3 * i];
        image.pixels[4 * i + 1] = frame.rgb[3 * i + 1];
        image.pixels[4 * i + 2] = frame.rgb[3 * i + 2];
        image.pixels[4 * i + 3] = 255;
    }
    return image;
}

Result<RgbaImage> letterbox(const RgbaImage& source, int width, int height, Rgba8 fill) {
    if (source.width <= 0 || source.height <= 0 ||
        source.pixels.size() != size_t(source.width) * size_t(source.height) * 4) {
        return makeError(ErrorCode::InvalidArgument, "letterbox: empty or malformed source image");
    }
    if (width <= 0 || height <= 0) {
        return makeError(
            ErrorCode::InvalidArgument,
            "letterbox: target size " + std::to_string(width) + "x" + std::to_string(height));
    }
    RgbaImage out = filled(width, height, fill);
    scaleInto(source.pixels.data(), source.width * 4, AV_PIX_FMT_RGBA, source.width, source.height,
              out, letterboxRect(source.width, source.height, width, height));
    return out;
}

Result<RgbaImage> composeSideBySide(const VideoFrame* speaker, const RgbaImage& listener,
                                    const SideBySideLayout& layout, Rgba8 fill) {
    if (layout.width <= 0 || layout.height <= 0)
        return makeError(ErrorCode::InvalidArgument, "side-by-side: empty layout");
    if (listener.width != layout.listener.width || listener.height != layout.listener.height ||
        listener.pixels.size() != size_t(listener.width) * size_t(listener.height) * 4) {
        return makeError(ErrorCode::InvalidArgument,
                         "side-by-side: listener image is " + std::to_string(listener.width) + "x" +
                             std::to_string(listener.height) + ", the layout expects " +
                             std::to_string(layout.listener.width) + "x" +
                             std::to_string(layout.listener.height));
    }
    RgbaImage out = filled(layout.width, layout.height, fill);
    if (speaker && speaker->width > 0 && speaker->height > 0 &&
        speaker->rgb.size() >= size_t(speaker->width) * size_t(speaker->height) * 3) {
        PixelRect content = letterboxRect(speaker->width, speaker->height,
                                          layout.speakerPanel.width, layout.speakerPanel.height);
        content.x += layout.speakerPanel.x;
        content.y += layout.speakerPanel.y;
        scaleInto(speaker->rgb.data(), speaker->width * 3, AV_PIX_FMT_RGB24, speaker->width,
                  speaker->height, out, content);
    }
    const size_t row = size_t(listener.width) * 4;
    for (int y = 0; y < listener.height; ++y) {
        std::memcpy(out.pixels.data() + (size_t(layout.listener.y + y) * size_t(layout.width) +
                                         size_t(layout.listener.x)) *
                                            4,
                    listener.pixels.data() + size_t(y) * row, row);
    }
    return out;
}

}  // namespace ls
