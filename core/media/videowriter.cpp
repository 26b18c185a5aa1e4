#include "core/media/videowriter.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <optional>
#include <utility>

#include "core/media/ffmpegutil.h"

extern "C" {
#include <libavutil/audio_fifo.h>
#include <libavutil/channel_layout.h>
#include <libavutil/opt.h>
#include <libswresample/swresample.h>
#include <libswscale/swscale.h>
}

namespace fs = std::filesystem;

namespace ls {

namespace {

constexpr int kMaxSide = 8192;
constexpr int kMaxConsecutiveErrors = 32;
constexpr std::array<const char*, 10> kPresets = {"ultrafast", "superfast", "veryfast", "faster",
                                                  "fast",      "medium",    "slow",     "slower",
                                                  "veryslow",  "placebo"};

struct SwrDeleter {
    void operator()(SwrContext* context) const { swr_free(&context); }
};
using SwrPtr = std::unique_ptr<SwrContext, SwrDeleter>;
struct FifoDeleter {
    void operator()(AVAudioFifo* fifo) const { av_audio_fifo_free(fifo); }
};
using FifoPtr = std::unique_ptr<AVAudioFifo, FifoDeleter>;
struct SwsDeleter {
    void operator()(SwsContext* context) const { sws_freeContext(context); }
};
using SwsPtr = std::unique_ptr<SwsContext, SwsDeleter>;

Error movedFrom() {
    return makeError(ErrorCode::InvalidArgument, "VideoWriter: used after being moved from");
}

// Pulls the best audio stream of a media file as planar float at a fixed rate and channel
// count, and after its end, silence.
class AudioSource {
public:
    static Result<std::unique_ptr<AudioSource>> open(const std::string& path) {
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
        LS_ASSIGN_OR_RETURN(ffmpeg::CodecContextPtr decoder,
                            ffmpeg::openDecoder(path, format.get(), index));
        auto source = std::unique_ptr<AudioSource>(new AudioSource);
        source->m_where = path + ": audio stream #" + std::to_string(index);
        source->m_format = std::move(format);
        source->m_decoder = std::move(decoder);
        source->m_stream = index;
        const AVCodecParameters* par = source->m_format->streams[index]->codecpar;
        source->m_sourceRate = par->sample_rate;
        source->m_sourceChannels = par->ch_layout.nb_channels;
        if (source->m_sourceRate <= 0 || source->m_sourceChannels <= 0) {
            return makeError(ErrorCode::Format,
                             source->m_where + ": unknown sample rate or channel count");
        }
        return source;
    }

    int sourceRate() const { return m_sourceRate; }
    int sourceChannels() const { return m_sourceChannels; }

    // Sets the output format; call once before read().
    Status setOutput(int rate, int channels) {
        m_rate = rate;
        m_channels = channels;
        m_fifo.reset(av_audio_fifo_alloc(AV_SAMPLE_FMT_FLTP, channels, 4096));
        if (!m_fifo)
            throw std::bad_alloc();
        return {};
    }

    // Writes `count` samples per channel into the planes of `frame` (FLTP, at least `count`
    // samples allocated), silence once the source has ended.
    Status read(AVFrame* frame, int count) {
        LS_TRY(fill(count));
        const int have = std::min(count, av_audio_fifo_size(m_fifo.get()));
        if (have > 0 &&
            av_audio_fifo_read(m_fifo.get(), reinterpret_cast<void**>(frame->data), have) < have) {
            return makeError(ErrorCode::Internal, m_where + ": audio FIFO read failed");
        }
        for (int c = 0; c < m_channels; ++c) {
            float* plane = reinterpret_cast<float*>(frame->data[c]);
            std::fill(plane + have, plane + count, 0.0f);
        }
        return {};
    }

private:
    AudioSource() = default;

    Status fill(int count) {
        int retries = 0;
        while (!m_ended && av_audio_fifo_size(m_fifo.get()) < count) {
            int ret = avcodec_receive_frame(m_decoder.get(), m_frame.get());
            if (ret == 0) {
                m_errors = 0;
                Status pushed = convert(m_frame.get());
                av_frame_unref(m_frame.get());
                LS_TRY(pushed);
                continue;
            }
            if (ret == AVERROR_EOF || (ret == AVERROR(EAGAIN) && m_flushSent)) {
                if (m_swr)
                    LS_TRY(convert(nullptr));
                m_ended = true;
                break;
            }
            if (ret != AVERROR(EAGAIN)) {
                if (++m_errors > kMaxConsecutiveErrors)
                    return corrupt(ret);
                continue;
            }
            ret = av_read_frame(m_format.get(), m_packet.get());
            if (ret == AVERROR(EAGAIN) && ++retries < 1000)
                continue;
            if (ret < 0) {
                // End of file, or a read error: what decoded so far is the audio.
                avcodec_send_packet(m_decoder.get(), nullptr);
                m_flushSent = true;
                continue;
            }
            if (m_packet->stream_index == m_stream) {
                ret = avcodec_send_packet(m_decoder.get(), m_packet.get());
                if (ret < 0 && ret != AVERROR(EAGAIN) && ++m_errors > kMaxConsecutiveErrors) {
                    av_packet_unref(m_packet.get());
                    return corrupt(ret);
                }
            }
            av_packet_unref(m_packet.get());
        }
        return {};
    }

    Error corrupt(int ret) const {
        return makeError(ErrorCode::Format, m_where + ": " + std::to_string(kMaxConsecutiveErrors) +
                                                " consecutive packets failed to decode (" +
                                                ffmpeg::errorString(ret) + ")");
    }

    // Converts a decoded frame (nullptr: flush the resampler) into the FIFO.
    Status convert(const AVFrame* frame) {
        if (frame && (!m_swr || frame->format != m_inFormat || frame->sample_rate != m_inRate ||
                      av_channel_layout_compare(&frame->ch_layout, &m_inLayout) != 0)) {
            if (m_swr)
                LS_TRY(convert(nullptr));
            LS_TRY(reset(frame));
        }
        if (!m_swr)
            return {};
        const int inCount = frame ? frame->nb_samples : 0;
        const int capacity = swr_get_out_samples(m_swr.get(), inCount) + 32;
        ffmpeg::FramePtr out = ffmpeg::makeFrame();
        out->format = AV_SAMPLE_FMT_FLTP;
        out->nb_samples = capacity;
        av_channel_layout_default(&out->ch_layout, m_channels);
        if (av_frame_get_buffer(out.get(), 0) < 0)
            throw std::bad_alloc();
        const int got = swr_convert(
            m_swr.get(), out->data, capacity,
            frame ? const_cast<const uint8_t**>(frame->extended_data) : nullptr, inCount);
        if (got < 0) {
            return makeError(ErrorCode::Format,
                             m_where + ": resampling failed (" + ffmpeg::errorString(got) + ")");
        }
        if (got > 0 &&
            av_audio_fifo_write(m_fifo.get(), reinterpret_cast<void**>(out->data), got) < got) {
            throw std::bad_alloc();
        }
        return {};
    }

    Status reset(const AVFrame* frame) {
        m_swr.reset();
        av_channel_layout_uninit(&m_inLayout);
        m_inFormat = frame->format;
        m_inRate = frame->sample_rate;
        AVChannelLayout in{};
        if (frame->ch_layout.order == AV_CHANNEL_ORDER_UNSPEC ||
            frame->ch_layout.nb_channels <= 0) {
            av_channel_layout_default(&in, std::max(1, frame->ch_layout.nb_channels));
        } else if (av_channel_layout_copy(&in, &frame->ch_layout) < 0) {
            throw std::bad_alloc();
        }
        if (av_channel_layout_copy(&m_inLayout, &frame->ch_layout) < 0)
            throw std::bad_alloc();
        AVChannelLayout outLayout{};
        av_channel_layout_default(&outLayout, m_channels);
        SwrContext* raw = nullptr;
        int ret = swr_alloc_set_opts2(&raw, &outLayout, AV_SAMPLE_FMT_FLTP, m_rate, &in,
                                      AVSampleFormat(m_inFormat), m_inRate, 0, nullptr);
        SwrPtr swr(raw);
        av_channel_layout_uninit(&in);
        if (ret >= 0)
            ret = swr_init(swr.get());
        if (ret < 0) {
            return makeError(ErrorCode::Unsupported, m_where + ": cannot convert its samples (" +
                                                         ffmpeg::errorString(ret) + ")");
        }
        m_swr = std::move(swr);
        return {};
    }

public:
    ~AudioSource() { av_channel_layout_uninit(&m_inLayout); }

private:
    std::string m_where;
    ffmpeg::FormatContextPtr m_format;
    ffmpeg::CodecContextPtr m_decoder;
    int m_stream = -1;
    int m_sourceRate = 0, m_sourceChannels = 0;
    int m_rate = 0, m_channels = 0;
    ffmpeg::PacketPtr m_packet = ffmpeg::makePacket();
    ffmpeg::FramePtr m_frame = ffmpeg::makeFrame();
    FifoPtr m_fifo;
    SwrPtr m_swr;
    int m_inFormat = -1, m_inRate = 0;
    AVChannelLayout m_inLayout{};
    bool m_flushSent = false, m_ended = false;
    int m_errors = 0;
};

int pickAacRate(const AVCodec* codec, int sourceRate) {
    if (!codec->supported_samplerates)
        return sourceRate;
    for (const int* r = codec->supported_samplerates; *r; ++r) {
        if (*r == sourceRate)
            return sourceRate;
    }
    return 48000;
}

}  // namespace

struct VideoWriter::Impl {
    std::string path, partialPath;
    VideoWriterSettings settings;
    int encodedWidth = 0, encodedHeight = 0;
    AVRational fps{30, 1};
    AVFormatContext* output = nullptr;
    ffmpeg::CodecContextPtr video, audio;
    AVStream* videoStream = nullptr;
    AVStream* audioStream = nullptr;
    std::unique_ptr<AudioSource> audioSource;
    SwsPtr sws;
    ffmpeg::FramePtr yuv = ffmpeg::makeFrame();
    ffmpeg::PacketPtr packet = ffmpeg::makePacket();
    std::vector<uint8_t> padded;
    int64_t frames = 0;
    int64_t audioSamples = 0;  // samples per channel sent to the audio encoder
    bool finished = false;
    std::optional<Error> failure;

    ~Impl() {
        closeOutput();
        if (!finished && !partialPath.empty()) {
            std::error_code ec;
            fs::remove(partialPath, ec);
        }
    }

    void closeOutput() {
        if (!output)
            return;
        if (output->pb && !(output->oformat->flags & AVFMT_NOFILE))
            avio_closep(&output->pb);
        avformat_free_context(output);
        output = nullptr;
    }

    Error fail(ErrorCode code, const std::string& message) {
        failure = makeError(code, path + ": " + message);
        return *failure;
    }

    // Sends packets the encoder has ready to the muxer.
    Status drain(AVCodecContext* encoder, AVStream* stream) {
        for (;;) {
            int ret = avcodec_receive_packet(encoder, packet.get());
            if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF)
                return {};
            if (ret < 0) {
                return fail(ErrorCode::Internal, std::string(encoder->codec->name) +
                                                     " encoder failed (" +
                                                     ffmpeg::errorString(ret) + ")");
            }
            if (packet->duration <= 0 && encoder->codec_type == AVMEDIA_TYPE_VIDEO)
                packet->duration = 1;
            av_packet_rescale_ts(packet.get(), encoder->time_base, stream->time_base);
            packet->stream_index = stream->index;
            ret = av_interleaved_write_frame(output, packet.get());
            av_packet_unref(packet.get());
            if (ret < 0) {
                return fail(ErrorCode::Io, "cannot write to " + partialPath + " (" +
                                               ffmpeg::errorString(ret) + ")");
            }
        }
    }

    int64_t audioTarget(int64_t frameCount) const {
        return int64_t(std::llround(double(frameCount) * double(fps.den) * audio->sample_rate /
                                    double(fps.num)));
    }

    Status sendAudio(int count) {
        ffmpeg::FramePtr frame = ffmpeg::makeFrame();
        frame->format = audio->sample_fmt;
        frame->nb_samples = count;
        frame->sample_rate = audio->sample_rate;
        if (av_channel_layout_copy(&frame->ch_layout, &audio->ch_layout) < 0 ||
            av_frame_get_buffer(frame.get(), 0) < 0) {
            throw std::bad_alloc();
        }
        Status read = audioSource->read(frame.get(), count);
        if (!read.ok()) {
            failure = read.error();
            return read;
        }
        frame->pts = audioSamples;
        const int ret = avcodec_send_frame(audio.get(), frame.get());
        if (ret < 0) {
            return fail(ErrorCode::Internal,
                        "AAC encoder refused audio (" + ffmpeg::errorString(ret) + ")");
        }
        audioSamples += count;
        return drain(audio.get(), audioStream);
    }

    // Encodes audio up to the video's current end; `last` completes it exactly.
    Status pumpAudio(bool last) {
        if (!audio)
            return {};
        const int64_t target = audioTarget(frames);
        const int frameSize = audio->frame_size > 0 ? audio->frame_size : 1024;
        while (audioSamples + frameSize <= target)
            LS_TRY(sendAudio(frameSize));
        if (last && audioSamples < target) {
            const bool small = audio->codec->capabilities &
                               (AV_CODEC_CAP_SMALL_LAST_FRAME | AV_CODEC_CAP_VARIABLE_FRAME_SIZE);
            LS_TRY(sendAudio(small ? int(target - audioSamples) : frameSize));
        }
        return {};
    }

    const uint8_t* paddedPixels(const RgbaImage& frame) {
        const int w = frame.width, h = frame.height;
        if (w == encodedWidth && h == encodedHeight)
            return frame.pixels.data();
        padded.resize(size_t(encodedWidth) * size_t(encodedHeight) * 4);
        const size_t srcRow = size_t(w) * 4, dstRow = size_t(encodedWidth) * 4;
        for (int y = 0; y < encodedHeight; ++y) {
            const uint8_t* src = frame.pixels.data() + size_t(std::min(y, h - 1)) * srcRow;
            uint8_t* dst = padded.data() + size_t(y) * dstRow;
            std::memcpy(dst, src, srcRow);
            if (encodedWidth > w)
                std::memcpy(dst + srcRow, src + srcRow - 4, 4);
        }
        return padded.data();
    }

    Status write(const RgbaImage& frame) {
        if (failure)
            return *failure;
        if (finished)
            return makeError(ErrorCode::InvalidArgument, path + ": write after finish()");
        if (frame.width != settings.width || frame.height != settings.height ||
            frame.pixels.size() != size_t(frame.width) * size_t(frame.height) * 4) {
            return makeError(ErrorCode::InvalidArgument,
                             path + ": frame " + std::to_string(frames) + " is " +
                                 std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                                 " with " + std::to_string(frame.pixels.size()) +
                                 " bytes; the writer was opened for " +
                                 std::to_string(settings.width) + "x" +
                                 std::to_string(settings.height) + " RGBA");
        }
        const uint8_t* pixels = paddedPixels(frame);
        if (av_frame_make_writable(yuv.get()) < 0)
            throw std::bad_alloc();
        const uint8_t* src[1] = {pixels};
        const int stride[1] = {encodedWidth * 4};
        sws_scale(sws.get(), src, stride, 0, encodedHeight, yuv->data, yuv->linesize);
        yuv->pts = frames;
        const int ret = avcodec_send_frame(video.get(), yuv.get());
        if (ret < 0) {
            return fail(ErrorCode::Internal, "libx264 refused frame " + std::to_string(frames) +
                                                 " (" + ffmpeg::errorString(ret) + ")");
        }
        ++frames;
        LS_TRY(drain(video.get(), videoStream));
        return pumpAudio(false);
    }

    Status finish() {
        if (failure)
            return *failure;
        if (finished)
            return {};
        if (frames == 0)
            return makeError(ErrorCode::InvalidArgument, path + ": no frames were written");
        int ret = avcodec_send_frame(video.get(), nullptr);
        if (ret < 0 && ret != AVERROR_EOF)
            return fail(ErrorCode::Internal, "flushing libx264: " + ffmpeg::errorString(ret));
        LS_TRY(drain(video.get(), videoStream));
        if (audio) {
            LS_TRY(pumpAudio(true));
            ret = avcodec_send_frame(audio.get(), nullptr);
            if (ret < 0 && ret != AVERROR_EOF)
                return fail(ErrorCode::Internal, "flushing AAC: " + ffmpeg::errorString(ret));
            LS_TRY(drain(audio.get(), audioStream));
        }
        ret = av_write_trailer(output);
        if (ret < 0) {
            return fail(ErrorCode::Io,
                        "cannot complete " + partialPath + " (" + ffmpeg::errorString(ret) + ")");
        }
        if (output->pb && avio_closep(&output->pb) < 0)
            return fail(ErrorCode::Io, "cannot close " + partialPath);
        closeOutput();
        std::error_code ec;
        fs::rename(partialPath, path, ec);
        if (ec) {
            return fail(ErrorCode::Io,
                        "cannot rename " + partialPath + " to it (" + ec.message() + ")");
        }
        finished = true;
        return {};
    }
};

VideoWriter::VideoWriter(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
VideoWriter::VideoWriter(VideoWriter&& other) noexcept = default;
VideoWriter& VideoWriter::operator=(VideoWriter&& other) noexcept = default;
VideoWriter::~VideoWriter() = default;

Result<VideoWriter> VideoWriter::open(const std::string& path, const VideoWriterSettings& s) {
    ffmpeg::initialise();
    auto bad = [&](const std::string& message) {
        return makeError(ErrorCode::InvalidArgument, path + ": " + message);
    };
    if (s.width < 2 || s.height < 2 || s.width > kMaxSide || s.height > kMaxSide) {
        return bad("video size " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                   ": expected 2..8192 pixels each");
    }
    if (!(s.fps > 0.0) || s.fps > 1000.0 || !std::isfinite(s.fps))
        return bad("frame rate " + std::to_string(s.fps) + ": expected 0 < fps <= 1000");
    if (s.crf < 0 || s.crf > 51)
        return bad("crf " + std::to_string(s.crf) + ": expected 0..51");
    if (std::find(kPresets.begin(), kPresets.end(), s.preset) == kPresets.end())
        return bad("unknown x264 preset '" + s.preset + "' (ultrafast .. placebo)");

    auto impl = std::make_unique<Impl>();
    impl->path = path;
    impl->settings = s;
    impl->encodedWidth = (s.width + 1) & ~1;
    impl->encodedHeight = (s.height + 1) & ~1;
    impl->fps = av_d2q(s.fps, 100000);

    const fs::path target(path);
    const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
        return makeError(ErrorCode::Io,
                         path + ": cannot write: folder " + folder.string() + " does not exist");
    if (fs::is_directory(target, ec))
        return makeError(ErrorCode::Io, path + ": is a folder, expected a video file name");

    const AVOutputFormat* container = av_guess_format(nullptr, path.c_str(), nullptr);
    if (!container)
        container = av_guess_format("mp4", nullptr, nullptr);
    if (!container ||
        avformat_query_codec(container, AV_CODEC_ID_H264, FF_COMPLIANCE_NORMAL) != 1) {
        return makeError(ErrorCode::Unsupported,
                         path + ": container '" + (container ? container->name : "?") +
                             "' cannot hold H.264 video (use .mp4, .mov or .mkv)");
    }
    const AVCodec* h264 = avcodec_find_encoder_by_name("libx264");
    if (!h264)
        return makeError(ErrorCode::Unsupported, path + ": this FFmpeg has no libx264 encoder");

    impl->partialPath = path + ".partial-" + std::to_string(::getpid()) +
                        (target.has_extension() ? target.extension().string() : ".mp4");
    int ret = avformat_alloc_output_context2(&impl->output, container, nullptr,
                                             impl->partialPath.c_str());
    if (ret < 0 || !impl->output)
        throw std::bad_alloc();
    AVFormatContext* out = impl->output;
    const bool globalHeader = out->oformat->flags & AVFMT_GLOBALHEADER;

    // Video: libx264, yuv420p, constant frame rate, a keyframe every ~2 s for cheap seeking.
    impl->video.reset(avcodec_alloc_context3(h264));
    if (!impl->video)
        throw std::bad_alloc();
    AVCodecContext* v = impl->video.get();
    v->width = impl->encodedWidth;
    v->height = impl->encodedHeight;
    v->pix_fmt = AV_PIX_FMT_YUV420P;
    v->time_base = av_inv_q(impl->fps);
    v->framerate = impl->fps;
    v->gop_size = std::max(1, int(std::lround(2.0 * s.fps)));
    v->sample_aspect_ratio = AVRational{1, 1};
    const bool hd = impl->encodedHeight >= 720;
    v->colorspace = hd ? AVCOL_SPC_BT709 : AVCOL_SPC_SMPTE170M;
    v->color_primaries = hd ? AVCOL_PRI_BT709 : AVCOL_PRI_SMPTE170M;
    v->color_trc = hd ? AVCOL_TRC_BT709 : AVCOL_TRC_SMPTE170M;
    v->color_range = AVCOL_RANGE_MPEG;
    v->thread_count = 0;
    if (globalHeader)
        v->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    AVDictionary* options = nullptr;
    av_dict_set(&options, "preset", s.preset.c_str(), 0);
    av_dict_set(&options, "crf", std::to_string(s.crf).c_str(), 0);
    ret = avcodec_open2(v, h264, &options);
    av_dict_free(&options);
    if (ret < 0) {
        return makeError(ErrorCode::Unsupported,
                         path + ": cannot open libx264 (" + ffmpeg::errorString(ret) + ")");
    }
    impl->videoStream = avformat_new_stream(out, nullptr);
    if (!impl->videoStream)
        throw std::bad_alloc();
    avcodec_parameters_from_context(impl->videoStream->codecpar, v);
    impl->videoStream->time_base = v->time_base;
    impl->videoStream->avg_frame_rate = impl->fps;
    impl->videoStream->r_frame_rate = impl->fps;

    impl->yuv->format = AV_PIX_FMT_YUV420P;
    impl->yuv->width = impl->encodedWidth;
    impl->yuv->height = impl->encodedHeight;
    impl->yuv->colorspace = v->colorspace;
    impl->yuv->color_range = AVCOL_RANGE_MPEG;
    if (av_frame_get_buffer(impl->yuv.get(), 0) < 0)
        throw std::bad_alloc();
    impl->sws.reset(sws_getContext(impl->encodedWidth, impl->encodedHeight, AV_PIX_FMT_RGBA,
                                   impl->encodedWidth, impl->encodedHeight, AV_PIX_FMT_YUV420P,
                                   SWS_BILINEAR | SWS_ACCURATE_RND, nullptr, nullptr, nullptr));
    if (!impl->sws)
        return makeError(ErrorCode::Unsupported, path + ": cannot convert RGBA to yuv420p");
    const int* coefficients = sws_getCoefficients(hd ? SWS_CS_ITU709 : SWS_CS_ITU601);
    sws_setColorspaceDetails(impl->sws.get(), coefficients, 1, coefficients, 0, 0, 1 << 16,
                             1 << 16);

    // Audio: AAC from the source file's best audio stream.
    if (!s.audioPath.empty()) {
        LS_ASSIGN_OR_RETURN(impl->audioSource, AudioSource::open(s.audioPath));
        const AVCodec* aac = avcodec_find_encoder(AV_CODEC_ID_AAC);
        if (!aac)
            return makeError(ErrorCode::Unsupported, path + ": this FFmpeg has no AAC encoder");
        impl->audio.reset(avcodec_alloc_context3(aac));
        if (!impl->audio)
            throw std::bad_alloc();
        AVCodecContext* a = impl->audio.get();
        const int channels = std::min(2, impl->audioSource->sourceChannels());
        a->sample_rate = pickAacRate(aac, impl->audioSource->sourceRate());
        a->sample_fmt = AV_SAMPLE_FMT_FLTP;
        av_channel_layout_default(&a->ch_layout, channels);
        a->bit_rate = channels == 1 ? std::min(s.audioBitrate, 96000) : s.audioBitrate;
        a->time_base = AVRational{1, a->sample_rate};
        if (globalHeader)
            a->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
        ret = avcodec_open2(a, aac, nullptr);
        if (ret < 0) {
            return makeError(ErrorCode::Unsupported, path + ": cannot open the AAC encoder for " +
                                                         s.audioPath + " (" +
                                                         ffmpeg::errorString(ret) + ")");
        }
        LS_TRY(impl->audioSource->setOutput(a->sample_rate, channels));
        impl->audioStream = avformat_new_stream(out, nullptr);
        if (!impl->audioStream)
            throw std::bad_alloc();
        avcodec_parameters_from_context(impl->audioStream->codecpar, a);
        impl->audioStream->time_base = a->time_base;
    }

    if (!(out->oformat->flags & AVFMT_NOFILE)) {
        ret = avio_open(&out->pb, impl->partialPath.c_str(), AVIO_FLAG_WRITE);
        if (ret < 0) {
            return makeError(ErrorCode::Io, path + ": cannot create " + impl->partialPath + " (" +
                                                ffmpeg::errorString(ret) + ")");
        }
    }
    AVDictionary* muxOptions = nullptr;
    if (std::strstr(out->oformat->name, "mp4") || std::strstr(out->oformat->name, "mov"))
        av_dict_set(&muxOptions, "movflags", "+faststart", 0);
    ret = avformat_write_header(out, &muxOptions);
    av_dict_free(&muxOptions);
    if (ret < 0) {
        return makeError(ErrorCode::Io, path + ": cannot write the header of " + impl->partialPath +
                                            " (" + ffmpeg::errorString(ret) + ")");
    }
    return VideoWriter(std::move(impl));
}

const std::string& VideoWriter::path() const {
    static const std::string none;
    return m_impl ? m_impl->path : none;
}

const VideoWriterSettings& VideoWriter::settings() const {
    static const VideoWriterSettings none;
    return m_impl ? m_impl->settings : none;
}

int VideoWriter::encodedWidth() const {
    return m_impl ? m_impl->encodedWidth : 0;
}

int VideoWriter::encodedHeight() const {
    return m_impl ? m_impl->encodedHeight : 0;
}

bool VideoWriter::hasAudio() const {
    return m_impl && m_impl->audio;
}

int64_t VideoWriter::framesWritten() const {
    return m_impl ? m_impl->frames : 0;
}

Status VideoWriter::write(const RgbaImage& frame) {
    if (!m_impl)
        return movedFrom();
    return m_impl->write(frame);
}

Status VideoWriter::finish() {
    if (!m_impl)
        return movedFrom();
    return m_impl->finish();
}

}  // namespace ls
