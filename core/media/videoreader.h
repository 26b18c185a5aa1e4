#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/base/result.h"

namespace ls {

// One decoded picture as packed 8-bit RGB.
struct VideoFrame {
    int64_t index = 0;              // round((pts - stream start) * fps)
    double timestampSeconds = 0.0;  // pts - stream start, seconds
    int width = 0;
    int height = 0;
    std::vector<uint8_t> rgb;  // width * height * 3 bytes, row-major, R G B per pixel
};

// Frame-accurate reading of the best video stream of a file (FFmpeg behind a pimpl).
// Move-only; a moved-from reader answers every read with an InvalidArgument error.
class VideoReader final {
public:
    // Errors: Io (missing/unreadable), Format (not media / unreadable container), NotFound (no
    // video stream: "x.wav: no video stream (found: 1 audio stream)"), Unsupported (no decoder,
    // unknown frame rate). Messages name the file.
    static Result<VideoReader> open(const std::string& path);

    VideoReader(VideoReader&& other) noexcept;
    VideoReader& operator=(VideoReader&& other) noexcept;
    VideoReader(const VideoReader&) = delete;
    VideoReader& operator=(const VideoReader&) = delete;
    ~VideoReader();

    const std::string& path() const;
    int width() const;  // of the stream, pixels (frames carry their own size)
    int height() const;
    double fps() const;  // FFmpeg's best guess of the frame rate
    // Exact when the container stores it (mp4/mov), else round(duration * fps).
    int64_t frameCount() const;
    double durationSeconds() const;

    // The next frame in presentation order (after open: frame 0; after frameAt(k): the frame
    // after k). End of stream: NotFound. A stream that ends far short of the frame count the
    // container declares, or that stops decoding, gives a Format error naming the file.
    Result<VideoFrame> readNext();
    // The frame whose index is `index`: seeks to the keyframe before it and decodes forward.
    // Where the stream has no frame with exactly that index (variable frame rate, dropped
    // frames) it returns the last frame before it, whose `index` says which it is.
    // index < 0: InvalidArgument; past the last frame: NotFound.
    Result<VideoFrame> frameAt(int64_t index);
    // The frame on screen at `seconds` from the stream start:
    // frameAt(floor(seconds * fps + 1e-6)) (the epsilon keeps k / fps on frame k).
    Result<VideoFrame> frameAtTime(double seconds);

private:
    struct Impl;
    explicit VideoReader(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> m_impl;
};

}  // namespace ls
