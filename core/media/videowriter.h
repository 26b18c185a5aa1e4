#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "core/base/image.h"
#include "core/base/result.h"

namespace ls {

struct VideoWriterSettings {
    // Size of the frames passed to write(), pixels (>= 2 each). An odd width or height is
    // padded to the next even number by repeating the last column / row (yuv420p needs even
    // sizes), so the encoded size is encodedWidth() x encodedHeight().
    int width = 512;
    int height = 512;
    // Constant frame rate, frames per second (> 0; stored as a rational, e.g. 29.97 as
    // 30000/1001).
    double fps = 30.0;
    // libx264 quality (0 lossless .. 51; 18-23 is visually good) and speed preset. The
    // defaults encode 512x512 at several hundred frames/s on 2 cores.
    int crf = 20;
    std::string preset = "veryfast";
    // Optional: the best audio stream of this media file (any FFmpeg reads) is decoded,
    // re-encoded as AAC (its own rate when AAC supports it, else 48 kHz; mono or stereo) and
    // muxed, trimmed or padded with silence to exactly framesWritten() / fps seconds.
    std::string audioPath;
    int audioBitrate = 128000;  // bits per second
};

// Writes an H.264 (libx264, yuv420p, BT.601/709 limited range, tagged) video at a constant
// frame rate into an MP4 (or whatever container the extension of `path` names: .mp4 .mov
// .mkv), fed RgbaImage frames one at a time. FFmpeg stays behind a pimpl.
//
// Crash- and Ctrl-C-safe: the file is written to "<path>.partial-<pid><ext>" in the same folder
// and renamed over `path` only by a successful finish(); a writer destroyed without finish()
// (or whose finish() failed) removes its partial file, so `path` never holds a half file.
//
// Frame count and timing are exact: frame i has pts i / fps, every frame lasts 1 / fps, and
// the file decodes back to framesWritten() frames and framesWritten() / fps seconds.
//
// Move-only; a moved-from writer answers every call with an InvalidArgument error.
class VideoWriter final {
public:
    // Errors (all name the file): InvalidArgument (size < 2 or > 8192, fps <= 0 or absurd,
    // crf outside 0..51, unknown preset), Io (the output folder is missing or not writable),
    // Unsupported (no libx264 or AAC encoder in this FFmpeg, an unknown container extension),
    // and for audioPath the errors of reading media (Io, Format, NotFound "no audio stream",
    // Unsupported), naming the audio file.
    static Result<VideoWriter> open(const std::string& path, const VideoWriterSettings& settings);

    VideoWriter(VideoWriter&& other) noexcept;
    VideoWriter& operator=(VideoWriter&& other) noexcept;
    VideoWriter(const VideoWriter&) = delete;
    VideoWriter& operator=(const VideoWriter&) = delete;
    // Without a successful finish(): discards the partial file.
    ~VideoWriter();

    const std::string& path() const;  // the final path
    const VideoWriterSettings& settings() const;
    int encodedWidth() const;  // settings().width rounded up to even
    int encodedHeight() const;
    bool hasAudio() const;
    int64_t framesWritten() const;

    // Appends one frame. InvalidArgument when its size is not settings().width x height (or
    // its pixel buffer is not width * height * 4 bytes); Io/Internal on encoder or disk
    // errors (the message names the file and the frame number). After an error the writer is
    // failed: later calls return the same error and finish() discards the file.
    Status write(const RgbaImage& frame);

    // Flushes the encoders, completes the audio to the video's duration, writes the trailer
    // and renames the partial file to path(). InvalidArgument when no frame was written.
    // Calling it again after success is a no-op.
    Status finish();

private:
    struct Impl;
    explicit VideoWriter(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> m_impl;
};

}  // namespace ls
