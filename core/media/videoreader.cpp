#include "core/media/videoreader.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "core/media/ffmpegutil.h"

extern "C" {
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

namespace ls {

namespace {

// Decoding forward is cheaper than a seek plus the decode from the keyframe when the target
// is this close ahead of the current position.
constexpr int64_t kMaxForwardDecode = 48;
// Consecutive packets that fail to decode before the stream counts as corrupt.
constexpr int kMaxConsecutiveErrors = 32;

bool isFullRangeYuvFormat(int format) {
    switch (format) {
        case AV_PIX_FMT_YUVJ420P:
        case AV_PIX_FMT_YUVJ422P:
        case AV_PIX_FMT_YUVJ444P:
        case AV_PIX_FMT_YUVJ440P:
        case AV_PIX_FMT_YUVJ411P:
            return true;
        default:
            return false;
    }
}

Error movedFrom() {
    return makeError(ErrorCode::InvalidArgument, "VideoReader: used after being moved from");
}

}  // namespace

struct VideoReader::Impl {
    std::string path;
    ffmpeg::FormatContextPtr format;
    ffmpeg::CodecContextPtr decoder;
    int stream = -1;
    AVRational timeBase{1, 1};
    int64_t startPts = 0;
    double fps = 0.0;
    int64_t frameCount = 0;
    bool frameCountExact = false;
    double duration = 0.0;
    int width = 0;
    int height = 0;

    ffmpeg::PacketPtr packet = ffmpeg::makePacket();
    ffmpeg::FramePtr scratch = ffmpeg::makeFrame();
    // A frame decoded but not yet handed out (frameAt looked one past its target, or a seek
    // decoded its first frame); readNext returns it first.
    ffmpeg::FramePtr pending = ffmpeg::makeFrame();
    bool hasPending = false;
    int64_t pendingIndex = 0;
    ffmpeg::FramePtr rgb = ffmpeg::makeFrame();
    SwsContext* sws = nullptr;

    bool flushSent = false;
    int64_t lastIndex = -1;  // index of the last frame taken from the decoder
    int consecutiveErrors = 0;
    std::string readProblem;  // why reading stopped early, if it did

    ~Impl() { sws_freeContext(sws); }

    int64_t ptsOf(const AVFrame* f) const {
        if (f->best_effort_timestamp != AV_NOPTS_VALUE)
            return f->best_effort_timestamp;
        return f->pts;
    }

    int64_t indexOf(const AVFrame* f) const {
        const int64_t pts = ptsOf(f);
        if (pts == AV_NOPTS_VALUE)
            return lastIndex + 1;
        return int64_t(std::llround(double(pts - startPts) * av_q2d(timeBase) * fps));
    }

    Error endOfStream() const {
        if (!readProblem.empty())
            return makeError(ErrorCode::Format, path + ": " + readProblem);
        const int64_t seen = lastIndex + 1;
        if (frameCountExact && double(seen) < 0.9 * double(frameCount) - 2.0) {
            return makeError(ErrorCode::Format, path + ": video stream ended after frame " +
                                                    std::to_string(seen) + " of the " +
                                                    std::to_string(frameCount) +
                                                    " the container declares (truncated file?)");
        }
        return makeError(ErrorCode::NotFound, path + ": end of video stream (after frame index " +
                                                  std::to_string(lastIndex) + ")");
    }

    // Decodes the next frame in presentation order into `out`.
    Status decodeRaw(AVFrame* out) {
        av_frame_unref(out);
        int retries = 0;
        for (;;) {
            int ret = avcodec_receive_frame(decoder.get(), out);
            if (ret == 0) {
                consecutiveErrors = 0;
                lastIndex = indexOf(out);
                return {};
            }
            if (ret == AVERROR_EOF)
                return endOfStream();
            if (ret != AVERROR(EAGAIN)) {
                if (++consecutiveErrors > kMaxConsecutiveErrors)
                    return corrupt(ret);
                continue;
            }
            if (flushSent)
                return endOfStream();
            // The decoder wants input: feed it the next packet of our stream.
            for (;;) {
                ret = av_read_frame(format.get(), packet.get());
                if (ret == AVERROR(EAGAIN) && ++retries < 1000)
                    continue;
                if (ret < 0) {
                    if (ret != AVERROR_EOF) {
                        readProblem = "read error after frame index " + std::to_string(lastIndex) +
                                      " (" + ffmpeg::errorString(ret) +
                                      "; truncated or corrupt file?)";
                    }
                    avcodec_send_packet(decoder.get(), nullptr);
                    flushSent = true;
                    break;
                }
                if (packet->stream_index != stream) {
                    av_packet_unref(packet.get());
                    continue;
                }
                if ((packet->flags & AV_PKT_FLAG_CORRUPT) && readProblem.empty()) {
                    readProblem = "incomplete or damaged packet after frame index " +
                                  std::to_string(lastIndex) + " (truncated or corrupt file?)";
                }
                ret = avcodec_send_packet(decoder.get(), packet.get());
                av_packet_unref(packet.get());
                if (ret < 0 && ret != AVERROR(EAGAIN)) {
                    if (++consecutiveErrors > kMaxConsecutiveErrors)
                        return corrupt(ret);
                    continue;
                }
                break;
            }
        }
    }

    Error corrupt(int ret) const {
        return makeError(ErrorCode::Format,
                         path + ": video stream #" + std::to_string(stream) + ": " +
                             std::to_string(kMaxConsecutiveErrors) +
                             " consecutive packets failed to decode after frame index " +
                             std::to_string(lastIndex) + " (" + ffmpeg::errorString(ret) + ")");
    }

    Result<VideoFrame> convert(const AVFrame* f, int64_t index) {
        const int w = f->width, h = f->height;
        if (w <= 0 || h <= 0) {
            return makeError(ErrorCode::Format, path + ": decoded frame " + std::to_string(index) +
                                                    " has size " + std::to_string(w) + "x" +
                                                    std::to_string(h));
        }
        sws = sws_getCachedContext(sws, w, h, AVPixelFormat(f->format), w, h, AV_PIX_FMT_RGB24,
                                   SWS_BICUBIC, nullptr, nullptr, nullptr);
        if (!sws) {
            const char* name = av_get_pix_fmt_name(AVPixelFormat(f->format));
            return makeError(ErrorCode::Unsupported, path + ": cannot convert pixel format '" +
                                                         (name ? name : "unknown") + "' to RGB");
        }
        // YUV matrix and range as the stream says (untagged: BT.601, or BT.709 for HD).
        int colorspace = f->colorspace;
        if (colorspace == AVCOL_SPC_UNSPECIFIED || colorspace == AVCOL_SPC_RESERVED) {
            colorspace = h >= 720 ? SWS_CS_ITU709 : SWS_CS_DEFAULT;
        }
        const int srcRange =
            f->color_range == AVCOL_RANGE_JPEG || isFullRangeYuvFormat(f->format) ? 1 : 0;
        sws_setColorspaceDetails(sws, sws_getCoefficients(colorspace), srcRange,
                                 sws_getCoefficients(SWS_CS_DEFAULT), 1, 0, 1 << 16, 1 << 16);

        if (rgb->width != w || rgb->height != h) {
            av_frame_unref(rgb.get());
            rgb->format = AV_PIX_FMT_RGB24;
            rgb->width = w;
            rgb->height = h;
            if (av_frame_get_buffer(rgb.get(), 0) < 0)
                throw std::bad_alloc();
        }
        sws_scale(sws, f->data, f->linesize, 0, h, rgb->data, rgb->linesize);

        VideoFrame out;
        out.index = index;
        const int64_t pts = ptsOf(f);
        out.timestampSeconds =
            pts == AV_NOPTS_VALUE ? double(index) / fps : double(pts - startPts) * av_q2d(timeBase);
        out.width = w;
        out.height = h;
        out.rgb.resize(size_t(w) * size_t(h) * 3);
        for (int y = 0; y < h; ++y) {
            std::memcpy(out.rgb.data() + size_t(y) * size_t(w) * 3,
                        rgb->data[0] + size_t(y) * size_t(rgb->linesize[0]), size_t(w) * 3);
        }
        return out;
    }

    Result<VideoFrame> readNext() {
        if (hasPending) {
            hasPending = false;
            return convert(pending.get(), pendingIndex);
        }
        LS_TRY(decodeRaw(scratch.get()));
        return convert(scratch.get(), lastIndex);
    }

    void resetDecoder() {
        avcodec_flush_buffers(decoder.get());
        flushSent = false;
        hasPending = false;
        lastIndex = -1;
        consecutiveErrors = 0;
        readProblem.clear();
    }

    // Decodes the first frame after a seek into `pending`.
    Status decodeFirstAfterSeek() {
        resetDecoder();
        LS_TRY(decodeRaw(pending.get()));
        hasPending = true;
        pendingIndex = lastIndex;
        return {};
    }

    // Opens the file again: the last resort for demuxers that cannot seek back to the start.
    Status reopen() {
        LS_ASSIGN_OR_RETURN(ffmpeg::FormatContextPtr again, ffmpeg::openInput(path));
        if (int(again->nb_streams) <= stream ||
            again->streams[stream]->codecpar->codec_type != AVMEDIA_TYPE_VIDEO) {
            return makeError(ErrorCode::Format, path + ": streams changed when reopened");
        }
        for (unsigned i = 0; i < again->nb_streams; ++i) {
            if (int(i) != stream)
                again->streams[i]->discard = AVDISCARD_ALL;
        }
        LS_ASSIGN_OR_RETURN(ffmpeg::CodecContextPtr codec,
                            ffmpeg::openDecoder(path, again.get(), stream));
        decoder = std::move(codec);
        format = std::move(again);
        return {};
    }

    // Positions at the start so that the next frame (left in `pending`) is the first one.
    Status seekToStart(int64_t target) {
        // A timestamp seek, then a byte seek, then reopening: MPEG-TS for one lands after the
        // first keyframe when asked for the start time.
        int ret = avformat_seek_file(format.get(), stream, INT64_MIN, startPts, startPts, 0);
        if (ret < 0)
            ret = av_seek_frame(format.get(), stream, startPts, AVSEEK_FLAG_BACKWARD);
        if (ret >= 0) {
            Status first = decodeFirstAfterSeek();
            if (first.ok() && pendingIndex <= target)
                return {};
        }
        if (!(format->iformat->flags & AVFMT_NO_BYTE_SEEK) &&
            av_seek_frame(format.get(), -1, 0, AVSEEK_FLAG_BYTE) >= 0) {
            Status first = decodeFirstAfterSeek();
            if (first.ok() && pendingIndex <= target)
                return {};
        }
        LS_TRY(reopen());
        return decodeFirstAfterSeek();
    }

    // Seeks so that the next decoded frame (left in `pending`) is at or before `target`.
    Status seekBefore(int64_t target) {
        double backoff = 0.0;
        for (int attempt = 0; attempt < 6; ++attempt) {
            const double t = double(target) / fps - backoff;
            if (t <= 0.0)
                break;
            const int64_t ts = startPts + int64_t(std::floor(t / av_q2d(timeBase)));
            const int ret = av_seek_frame(format.get(), stream, ts, AVSEEK_FLAG_BACKWARD);
            if (ret < 0)
                break;  // not seekable here: start from the beginning
            Status first = decodeFirstAfterSeek();
            if (first.ok() && pendingIndex <= target)
                return {};
            if (!first.ok() && first.error().code != ErrorCode::NotFound)
                return first;
            // Landed after the target (B-frame reordering, a sparse index) or at the very
            // end: seek further back.
            backoff = backoff == 0.0 ? 1.0 : 4.0 * backoff;
        }
        return seekToStart(target);
    }

    Result<VideoFrame> frameAt(int64_t target) {
        if (target < 0) {
            return makeError(
                ErrorCode::InvalidArgument,
                path + ": frame index: expected >= 0, found " + std::to_string(target));
        }
        bool forward = hasPending
                           ? (pendingIndex <= target && target - pendingIndex <= kMaxForwardDecode)
                           : (lastIndex >= 0 && target > lastIndex &&
                              target - lastIndex <= kMaxForwardDecode && !flushSent);
        if (!forward)
            LS_TRY(seekBefore(target));

        // Walk forward keeping the newest frame at or before the target in `pending`.
        ffmpeg::FramePtr& prev = pending;
        bool havePrev = false;
        int64_t prevIndex = -1;
        if (hasPending) {
            hasPending = false;
            havePrev = true;
            prevIndex = pendingIndex;
        }
        for (;;) {
            if (havePrev && prevIndex == target)
                return convert(prev.get(), prevIndex);
            if (havePrev && prevIndex > target)
                return convert(prev.get(), prevIndex);
            Status next = decodeRaw(scratch.get());
            if (!next.ok()) {
                if (next.error().code == ErrorCode::NotFound) {
                    return makeError(ErrorCode::NotFound,
                                     path + ": frame " + std::to_string(target) +
                                         " is past the end of the video (last frame index " +
                                         std::to_string(havePrev ? prevIndex : lastIndex) + ")");
                }
                return next.error();
            }
            const int64_t index = lastIndex;
            if (index > target && !havePrev && forward) {
                // A gap right after the frame handed out last: that frame is the one on
                // screen at `target`. Seek back to decode it again.
                forward = false;
                LS_TRY(seekBefore(target));
                hasPending = false;
                havePrev = true;
                prevIndex = pendingIndex;
                continue;
            }
            if (index > target && havePrev) {
                // No frame carries exactly `target`: the one before it is on screen then.
                std::swap(prev, scratch);
                hasPending = true;
                pendingIndex = index;
                return convert(scratch.get(), prevIndex);
            }
            std::swap(prev, scratch);
            havePrev = true;
            prevIndex = index;
        }
    }
};

VideoReader::VideoReader(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
VideoReader::VideoReader(VideoReader&& other) noexcept = default;
VideoReader& VideoReader::operator=(VideoReader&& other) noexcept = default;
VideoReader::~VideoReader() = default;

Result<VideoReader> VideoReader::open(const std::string& path) {
    LS_ASSIGN_OR_RETURN(ffmpeg::FormatContextPtr format, ffmpeg::openInput(path));
    const int stream = ffmpeg::findBestStream(format.get(), AVMEDIA_TYPE_VIDEO);
    if (stream < 0) {
        return makeError(ErrorCode::NotFound, path + ": no video stream (found: " +
                                                  ffmpeg::describeStreams(format.get()) + ")");
    }
    for (unsigned i = 0; i < format->nb_streams; ++i) {
        if (int(i) != stream)
            format->streams[i]->discard = AVDISCARD_ALL;
    }
    AVStream* st = format->streams[stream];
    const AVRational rate = av_guess_frame_rate(format.get(), st, nullptr);
    if (rate.num <= 0 || rate.den <= 0) {
        return makeError(ErrorCode::Unsupported, path + ": video stream #" +
                                                     std::to_string(stream) +
                                                     ": cannot determine its frame rate");
    }
    LS_ASSIGN_OR_RETURN(ffmpeg::CodecContextPtr decoder,
                        ffmpeg::openDecoder(path, format.get(), stream));

    auto impl = std::make_unique<Impl>();
    impl->path = path;
    impl->stream = stream;
    impl->timeBase = st->time_base;
    impl->startPts = st->start_time != AV_NOPTS_VALUE ? st->start_time : 0;
    impl->fps = av_q2d(rate);
    impl->width = st->codecpar->width;
    impl->height = st->codecpar->height;
    if (st->duration != AV_NOPTS_VALUE && st->duration > 0) {
        impl->duration = double(st->duration) * av_q2d(st->time_base);
    } else if (format->duration != AV_NOPTS_VALUE && format->duration > 0) {
        impl->duration = double(format->duration) / AV_TIME_BASE;
    }
    if (st->nb_frames > 0) {
        impl->frameCount = st->nb_frames;
        impl->frameCountExact = true;
    } else {
        impl->frameCount = int64_t(std::llround(impl->duration * impl->fps));
    }
    impl->format = std::move(format);
    impl->decoder = std::move(decoder);
    // Frame indices count from the first frame's own timestamp: stream start times can sit
    // before it (AVI with B-frames reports 0 while its first picture has pts 1).
    if (Status first = impl->decodeRaw(impl->pending.get()); !first.ok()) {
        if (first.error().code != ErrorCode::NotFound)
            return first.error();
        return makeError(ErrorCode::Format, path + ": video stream #" + std::to_string(stream) +
                                                ": no frame could be decoded");
    }
    const int64_t firstPts = impl->ptsOf(impl->pending.get());
    if (firstPts != AV_NOPTS_VALUE)
        impl->startPts = firstPts;
    impl->hasPending = true;
    impl->pendingIndex = impl->lastIndex = impl->indexOf(impl->pending.get());
    return VideoReader(std::move(impl));
}

const std::string& VideoReader::path() const {
    static const std::string kEmpty;
    return m_impl ? m_impl->path : kEmpty;
}
int VideoReader::width() const {
    return m_impl ? m_impl->width : 0;
}
int VideoReader::height() const {
    return m_impl ? m_impl->height : 0;
}
double VideoReader::fps() const {
    return m_impl ? m_impl->fps : 0.0;
}
int64_t VideoReader::frameCount() const {
    return m_impl ? m_impl->frameCount : 0;
}
double VideoReader::durationSeconds() const {
    return m_impl ? m_impl->duration : 0.0;
}

Result<VideoFrame> VideoReader::readNext() {
    if (!m_impl)
        return movedFrom();
    return m_impl->readNext();
}

Result<VideoFrame> VideoReader::frameAt(int64_t index) {
    if (!m_impl)
        return movedFrom();
    return m_impl->frameAt(index);
}

Result<VideoFrame> VideoReader::frameAtTime(double seconds) {
    if (!m_impl)
        return movedFrom();
    if (!std::isfinite(seconds)) {
        return makeError(ErrorCode::InvalidArgument,
                         m_impl->path + ": frame time: expected a finite number of seconds");
    }
    // The small epsilon keeps k / fps (computed in floating point) on frame k.
    return m_impl->frameAt(int64_t(std::floor(seconds * m_impl->fps + 1e-6)));
}

}  // namespace ls
