#include "core/media/audiodecoder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "core/media/ffmpegutil.h"

extern "C" {
#include <libavutil/channel_layout.h>
#include <libswresample/swresample.h>
}

namespace ls {

namespace {

struct SwrDeleter {
    void operator()(SwrContext* context) const { swr_free(&context); }
};
using SwrPtr = std::unique_ptr<SwrContext, SwrDeleter>;

std::string seconds(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f s", s);
    return buf;
}

// Converts decoded frames of whatever layout/format/rate to mono float at the target rate.
class MonoConverter {
public:
    MonoConverter(std::string where, int outRate) : m_where(std::move(where)), m_outRate(outRate) {}
    ~MonoConverter() {
        av_channel_layout_uninit(&m_frameLayout);
        av_channel_layout_uninit(&m_inLayout);
    }

    Status push(const AVFrame* frame, std::vector<float>& out) {
        if (!m_swr || frame->format != m_inFormat || frame->sample_rate != m_inRate ||
            av_channel_layout_compare(&frame->ch_layout, &m_frameLayout) != 0) {
            LS_TRY(flush(out));
            LS_TRY(reset(frame));
        }
        return convert(frame->extended_data, frame->nb_samples, out);
    }

    Status flush(std::vector<float>& out) {
        if (!m_swr)
            return {};
        return convert(nullptr, 0, out);
    }

private:
    Status reset(const AVFrame* frame) {
        m_swr.reset();
        av_channel_layout_uninit(&m_frameLayout);
        av_channel_layout_uninit(&m_inLayout);
        // Kept as the frame says, to notice a change; m_inLayout is what swresample gets.
        if (av_channel_layout_copy(&m_frameLayout, &frame->ch_layout) < 0)
            throw std::bad_alloc();
        m_inFormat = frame->format;
        m_inRate = frame->sample_rate;
        int channels = frame->ch_layout.nb_channels;
        if (channels <= 0 || m_inRate <= 0) {
            return makeError(ErrorCode::Format, m_where + ": decoded frame has " +
                                                    std::to_string(channels) + " channels at " +
                                                    std::to_string(m_inRate) + " Hz");
        }
        if (frame->ch_layout.order == AV_CHANNEL_ORDER_UNSPEC) {
            av_channel_layout_default(&m_inLayout, channels);
        } else if (av_channel_layout_copy(&m_inLayout, &frame->ch_layout) < 0) {
            throw std::bad_alloc();
        }
        AVChannelLayout mono = AV_CHANNEL_LAYOUT_MONO;
        SwrContext* raw = nullptr;
        int ret = swr_alloc_set_opts2(&raw, &mono, AV_SAMPLE_FMT_FLT, m_outRate, &m_inLayout,
                                      AVSampleFormat(m_inFormat), m_inRate, 0, nullptr);
        SwrPtr swr(raw);
        if (ret < 0) {
            return makeError(ErrorCode::Unsupported, m_where + ": cannot convert its samples (" +
                                                         ffmpeg::errorString(ret) + ")");
        }
        // Equal-weight average of all channels, the same downmix readWav applies.
        std::vector<double> matrix(size_t(channels), 1.0 / channels);
        ret = swr_set_matrix(swr.get(), matrix.data(), channels);
        if (ret >= 0)
            ret = swr_init(swr.get());
        if (ret < 0) {
            return makeError(ErrorCode::Unsupported, m_where + ": cannot set up resampling from " +
                                                         std::to_string(channels) +
                                                         " channels at " +
                                                         std::to_string(m_inRate) + " Hz (" +
                                                         ffmpeg::errorString(ret) + ")");
        }
        m_swr = std::move(swr);
        return {};
    }

    Status convert(const uint8_t* const* in, int inCount, std::vector<float>& out) {
        const int capacity = swr_get_out_samples(m_swr.get(), inCount);
        if (capacity < 0) {
            return makeError(ErrorCode::Internal,
                             m_where + ": swr_get_out_samples: " + ffmpeg::errorString(capacity));
        }
        if (capacity == 0 && inCount == 0)
            return {};
        const size_t at = out.size();
        out.resize(at + size_t(capacity) + 16);
        uint8_t* dst = reinterpret_cast<uint8_t*>(out.data() + at);
        const int got =
            swr_convert(m_swr.get(), &dst, capacity + 16, const_cast<const uint8_t**>(in), inCount);
        if (got < 0) {
            out.resize(at);
            return makeError(ErrorCode::Format,
                             m_where + ": resampling failed (" + ffmpeg::errorString(got) + ")");
        }
        out.resize(at + size_t(got));
        return {};
    }

    std::string m_where;
    int m_outRate;
    SwrPtr m_swr;
    int m_inFormat = -1;
    int m_inRate = 0;
    AVChannelLayout m_frameLayout{};
    AVChannelLayout m_inLayout{};
};

}  // namespace

namespace {

std::string clock(double s) {
    const int64_t t = int64_t(s);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", (long long)(t / 3600),
                  (long long)(t / 60 % 60), (long long)(t % 60));
    return buf;
}

Error tooLong(const std::string& path, const std::string& length, double maxSeconds) {
    return makeError(ErrorCode::Unsupported,
                     path + ": the audio is " + length + " long; clips up to " + clock(maxSeconds) +
                         " are supported (memory grows with the clip): cut it into parts, e.g. "
                         "ffmpeg -i in.wav -ss 0 -t 3600 part1.wav");
}

}  // namespace

Result<AudioBuffer> decodeAudio(const std::string& path, int sampleRate, Progress& progress,
                                double maxSeconds) {
    if (sampleRate <= 0) {
        return makeError(
            ErrorCode::InvalidArgument,
            path + ": decode sample rate: expected > 0, found " + std::to_string(sampleRate));
    }
    LS_ASSIGN_OR_RETURN(ffmpeg::FormatContextPtr format, ffmpeg::openInput(path));
    const int index = ffmpeg::findBestStream(format.get(), AVMEDIA_TYPE_AUDIO);
    if (index < 0) {
        return makeError(ErrorCode::NotFound, path + ": no audio stream (found: " +
                                                  ffmpeg::describeStreams(format.get()) + ")");
    }
    for (unsigned i = 0; i < format->nb_streams; ++i) {
        if (int(i) != index)
            format->streams[i]->discard = AVDISCARD_ALL;
    }
    AVStream* st = format->streams[index];
    LS_ASSIGN_OR_RETURN(ffmpeg::CodecContextPtr decoder,
                        ffmpeg::openDecoder(path, format.get(), index));
    const std::string where = path + ": audio stream #" + std::to_string(index) + " (" +
                              avcodec_get_name(st->codecpar->codec_id) + ")";

    // The stream's own duration, when the container states one (not a bitrate guess), is what
    // a complete file must decode to; much less means the file was cut short.
    double declaredSeconds = 0.0;
    if (st->duration != AV_NOPTS_VALUE && st->duration > 0 &&
        format->duration_estimation_method != AVFMT_DURATION_FROM_BITRATE) {
        declaredSeconds = double(st->duration) * av_q2d(st->time_base);
    }
    const double progressSeconds =
        declaredSeconds > 0.0
            ? declaredSeconds
            : (format->duration > 0 ? double(format->duration) / AV_TIME_BASE : 0.0);
    const int64_t progressTotal = int64_t(progressSeconds * 1000.0);
    if (maxSeconds > 0 && progressSeconds > maxSeconds + 1.0)
        return tooLong(path, clock(progressSeconds), maxSeconds);

    AudioBuffer out;
    out.sampleRate = sampleRate;
    MonoConverter converter(where, sampleRate);
    ffmpeg::PacketPtr packet = ffmpeg::makePacket();
    ffmpeg::FramePtr frame = ffmpeg::makeFrame();
    int64_t packets = 0, decodeErrors = 0;
    int retries = 0;
    int64_t corruptPackets = 0;
    bool lastPacketCorrupt = false;
    double firstCorruptSeconds = 0.0;
    std::string firstDecodeError;

    auto drain = [&]() -> Status {
        for (;;) {
            const int ret = avcodec_receive_frame(decoder.get(), frame.get());
            if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF)
                return {};
            if (ret < 0) {
                if (decodeErrors++ == 0)
                    firstDecodeError = ffmpeg::errorString(ret);
                return {};
            }
            Status pushed = converter.push(frame.get(), out.samples);
            av_frame_unref(frame.get());
            LS_TRY(pushed);
        }
    };

    progress.update(0, progressTotal, "decoding audio");
    for (;;) {
        int ret = av_read_frame(format.get(), packet.get());
        if (ret == AVERROR_EOF)
            break;
        if (ret == AVERROR(EAGAIN) && ++retries < 1000)
            continue;
        if (ret < 0) {
            return makeError(ErrorCode::Format, where + ": read error after " +
                                                    seconds(out.durationSeconds()) + " of audio (" +
                                                    ffmpeg::errorString(ret) + ")");
        }
        if (packet->stream_index != index) {
            av_packet_unref(packet.get());
            continue;
        }
        ++packets;
        // Demuxers flag short reads (a file cut mid-packet) and damaged packets as corrupt.
        lastPacketCorrupt = packet->flags & AV_PKT_FLAG_CORRUPT;
        if (lastPacketCorrupt && corruptPackets++ == 0)
            firstCorruptSeconds = out.durationSeconds();
        ret = avcodec_send_packet(decoder.get(), packet.get());
        av_packet_unref(packet.get());
        if (ret < 0 && ret != AVERROR(EAGAIN)) {
            if (decodeErrors++ == 0)
                firstDecodeError = ffmpeg::errorString(ret);
        }
        LS_TRY(drain());
        if (maxSeconds > 0 && out.durationSeconds() > maxSeconds + 1.0)
            return tooLong(path, "over " + clock(maxSeconds), maxSeconds);
        if (packets % 64 == 0) {
            if (progress.isCancelled()) {
                return makeError(ErrorCode::Cancelled, path + ": audio decoding cancelled");
            }
            progress.update(int64_t(out.durationSeconds() * 1000.0), progressTotal,
                            "decoding audio");
        }
    }
    avcodec_send_packet(decoder.get(), nullptr);
    LS_TRY(drain());
    LS_TRY(converter.flush(out.samples));

    if (out.samples.empty() && (decodeErrors > 0 || packets > 0)) {
        return makeError(ErrorCode::Format,
                         where + ": no audio could be decoded from " + std::to_string(packets) +
                             " packets (" + std::to_string(decodeErrors) + " decode errors" +
                             (firstDecodeError.empty() ? "" : "; first: " + firstDecodeError) +
                             ")");
    }
    if (decodeErrors > std::max<int64_t>(8, packets / 10)) {
        return makeError(ErrorCode::Format,
                         where + ": corrupt: " + std::to_string(decodeErrors) + " of " +
                             std::to_string(packets) +
                             " packets failed to decode (first: " + firstDecodeError + ")");
    }
    if (lastPacketCorrupt || corruptPackets > std::max<int64_t>(2, packets / 100)) {
        return makeError(ErrorCode::Format,
                         where + ": truncated or corrupt: " + std::to_string(corruptPackets) +
                             " incomplete or damaged packets, the first after " +
                             seconds(firstCorruptSeconds) + " of audio");
    }
    const double decoded = out.durationSeconds();
    if (declaredSeconds > 0.0 && decoded + 0.25 + 0.02 * declaredSeconds < declaredSeconds) {
        return makeError(ErrorCode::Format, where + ": truncated: the stream declares " +
                                                seconds(declaredSeconds) + ", only " +
                                                seconds(decoded) + " could be decoded");
    }
    progress.update(progressTotal > 0 ? progressTotal : int64_t(decoded * 1000.0),
                    progressTotal > 0 ? progressTotal : int64_t(decoded * 1000.0),
                    "decoding audio");
    return out;
}

}  // namespace ls
