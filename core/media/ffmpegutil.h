#pragma once

// Internal to core/media: shared FFmpeg plumbing. Not a public header (it includes FFmpeg).

#include <memory>
#include <string>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/avutil.h>
}

#include "core/base/result.h"

namespace ls::ffmpeg {

// Routes FFmpeg's own log output to ls::logDebug (so the CLI stays clean unless asked for
// debug output). Idempotent and thread-safe; every entry point of core/media calls it.
void initialise();

// av_strerror as a string.
std::string errorString(int averror);

struct FormatContextDeleter {
    void operator()(AVFormatContext* context) const;
};
struct CodecContextDeleter {
    void operator()(AVCodecContext* context) const;
};
struct FrameDeleter {
    void operator()(AVFrame* frame) const;
};
struct PacketDeleter {
    void operator()(AVPacket* packet) const;
};
using FormatContextPtr = std::unique_ptr<AVFormatContext, FormatContextDeleter>;
using CodecContextPtr = std::unique_ptr<AVCodecContext, CodecContextDeleter>;
using FramePtr = std::unique_ptr<AVFrame, FrameDeleter>;
using PacketPtr = std::unique_ptr<AVPacket, PacketDeleter>;

FramePtr makeFrame();
PacketPtr makePacket();

// Opens `path` and reads its stream information. Io error when the file is missing or
// unreadable, Format error when FFmpeg cannot make sense of it.
Result<FormatContextPtr> openInput(const std::string& path);

// "1 video stream, 2 audio streams" or "no streams", for "no X stream" messages.
std::string describeStreams(const AVFormatContext* format);

// The best stream of `type`, skipping attached pictures (cover art); -1 when there is none.
int findBestStream(AVFormatContext* format, AVMediaType type);

// Opens a decoder for stream `index`. Unsupported when FFmpeg has no decoder for its codec.
Result<CodecContextPtr> openDecoder(const std::string& path, AVFormatContext* format, int index);

}  // namespace ls::ffmpeg
