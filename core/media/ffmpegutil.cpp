#include "core/media/ffmpegutil.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "core/base/log.h"

namespace ls::ffmpeg {

namespace {

// The last error FFmpeg logged on this thread, to explain a bare AVERROR_INVALIDDATA.
thread_local std::string t_lastError;

void logCallback(void* avcl, int level, const char* fmt, va_list args) {
    const bool keep = level <= AV_LOG_ERROR;
    if (level > AV_LOG_WARNING || (!keep && logLevel() > LogLevel::Debug))
        return;
    char line[1024];
    int printPrefix = 0;
    av_log_format_line2(avcl, level, fmt, args, line, sizeof line, &printPrefix);
    std::string message = line;
    while (!message.empty() && (message.back() == '\n' || message.back() == '\r')) {
        message.pop_back();
    }
    if (message.empty())
        return;
    if (keep)
        t_lastError = message;
    logDebug("ffmpeg: " + message);
}

std::string takeLastError() {
    std::string e;
    std::swap(e, t_lastError);
    return e;
}

}  // namespace

void initialise() {
    static std::once_flag once;
    std::call_once(once, [] {
        av_log_set_level(AV_LOG_WARNING);
        av_log_set_callback(logCallback);
    });
}

std::string errorString(int averror) {
    char buf[AV_ERROR_MAX_STRING_SIZE] = {};
    if (av_strerror(averror, buf, sizeof buf) < 0) {
        std::snprintf(buf, sizeof buf, "error %d", averror);
    }
    return buf;
}

void FormatContextDeleter::operator()(AVFormatContext* context) const {
    avformat_close_input(&context);
}
void CodecContextDeleter::operator()(AVCodecContext* context) const {
    avcodec_free_context(&context);
}
void FrameDeleter::operator()(AVFrame* frame) const {
    av_frame_free(&frame);
}
void PacketDeleter::operator()(AVPacket* packet) const {
    av_packet_free(&packet);
}

FramePtr makeFrame() {
    FramePtr frame(av_frame_alloc());
    if (!frame)
        throw std::bad_alloc();
    return frame;
}

PacketPtr makePacket() {
    PacketPtr packet(av_packet_alloc());
    if (!packet)
        throw std::bad_alloc();
    return packet;
}

Result<FormatContextPtr> openInput(const std::string& path) {
    initialise();
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status)) {
        return makeError(ErrorCode::Io, path + ": cannot open: no such file");
    }
    if (std::filesystem::is_directory(status)) {
        return makeError(ErrorCode::Io, path + ": is a directory, expected a media file");
    }
    if (std::FILE* probe = std::fopen(path.c_str(), "rb")) {
        std::fclose(probe);
    } else {
        return makeError(ErrorCode::Io,
                         path + ": cannot open for reading (" + std::strerror(errno) + ")");
    }
    if (std::filesystem::is_regular_file(status) && std::filesystem::file_size(path, ec) == 0) {
        return makeError(ErrorCode::Format, path + ": empty file, expected media");
    }

    AVFormatContext* raw = nullptr;
    takeLastError();
    int ret = avformat_open_input(&raw, path.c_str(), nullptr, nullptr);
    if (ret < 0) {
        const ErrorCode code =
            ret == AVERROR(ENOENT) || ret == AVERROR(EACCES) ? ErrorCode::Io : ErrorCode::Format;
        const std::string detail = takeLastError();
        return makeError(code, path + ": FFmpeg cannot read it as media (" + errorString(ret) +
                                   (detail.empty() ? "" : ": " + detail) +
                                   "; not a media file, or truncated?)");
    }
    FormatContextPtr format(raw);
    ret = avformat_find_stream_info(format.get(), nullptr);
    if (ret < 0) {
        const std::string detail = takeLastError();
        return makeError(ErrorCode::Format, path + ": cannot read stream information (" +
                                                errorString(ret) +
                                                (detail.empty() ? "" : ": " + detail) + ")");
    }
    return format;
}

std::string describeStreams(const AVFormatContext* format) {
    int counts[AVMEDIA_TYPE_NB] = {};
    int other = 0;
    for (unsigned i = 0; i < format->nb_streams; ++i) {
        const AVStream* st = format->streams[i];
        const int type = st->codecpar->codec_type;
        const bool cover = st->disposition & AV_DISPOSITION_ATTACHED_PIC;
        if (type >= 0 && type < AVMEDIA_TYPE_NB && !cover) {
            ++counts[type];
        } else {
            ++other;
        }
    }
    std::string out;
    auto add = [&](int n, const char* what) {
        if (n == 0)
            return;
        if (!out.empty())
            out += ", ";
        out += std::to_string(n) + " " + what + (n == 1 ? " stream" : " streams");
    };
    add(counts[AVMEDIA_TYPE_VIDEO], "video");
    add(counts[AVMEDIA_TYPE_AUDIO], "audio");
    add(counts[AVMEDIA_TYPE_SUBTITLE], "subtitle");
    add(counts[AVMEDIA_TYPE_DATA], "data");
    add(counts[AVMEDIA_TYPE_ATTACHMENT], "attachment");
    add(other, "other");
    return out.empty() ? "no streams" : out;
}

int findBestStream(AVFormatContext* format, AVMediaType type) {
    const int best = av_find_best_stream(format, type, -1, -1, nullptr, 0);
    if (best >= 0 && !(format->streams[best]->disposition & AV_DISPOSITION_ATTACHED_PIC)) {
        return best;
    }
    for (unsigned i = 0; i < format->nb_streams; ++i) {
        const AVStream* st = format->streams[i];
        if (st->codecpar->codec_type == type && !(st->disposition & AV_DISPOSITION_ATTACHED_PIC)) {
            return int(i);
        }
    }
    return -1;
}

Result<CodecContextPtr> openDecoder(const std::string& path, AVFormatContext* format, int index) {
    const AVStream* st = format->streams[index];
    const char* kind = av_get_media_type_string(st->codecpar->codec_type);
    const std::string where =
        path + ": " + (kind ? kind : "unknown") + " stream #" + std::to_string(index);
    const AVCodec* codec = avcodec_find_decoder(st->codecpar->codec_id);
    if (!codec) {
        return makeError(
            ErrorCode::Unsupported,
            where + ": no decoder for codec '" + avcodec_get_name(st->codecpar->codec_id) + "'");
    }
    CodecContextPtr context(avcodec_alloc_context3(codec));
    if (!context)
        throw std::bad_alloc();
    int ret = avcodec_parameters_to_context(context.get(), st->codecpar);
    if (ret < 0) {
        return makeError(ErrorCode::Format,
                         where + ": bad codec parameters (" + errorString(ret) + ")");
    }
    context->pkt_timebase = st->time_base;
    context->thread_count = 0;  // FFmpeg picks
    ret = avcodec_open2(context.get(), codec, nullptr);
    if (ret < 0) {
        return makeError(ErrorCode::Format, where + ": cannot open the " + codec->name +
                                                " decoder (" + errorString(ret) + ")");
    }
    return context;
}

}  // namespace ls::ffmpeg
