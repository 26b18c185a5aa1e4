#include "core/media/mediainfo.h"

#include <cmath>

#include "core/media/ffmpegutil.h"

namespace ls {

Result<MediaInfo> probeMedia(const std::string& path) {
    LS_ASSIGN_OR_RETURN(ffmpeg::FormatContextPtr format, ffmpeg::openInput(path));
    MediaInfo info;
    info.path = path;
    info.container = format->iformat && format->iformat->name ? format->iformat->name : "";
    if (format->duration != AV_NOPTS_VALUE && format->duration > 0) {
        info.durationSeconds = double(format->duration) / AV_TIME_BASE;
    }

    const int video = ffmpeg::findBestStream(format.get(), AVMEDIA_TYPE_VIDEO);
    if (video >= 0) {
        AVStream* st = format->streams[video];
        info.hasVideo = true;
        info.width = st->codecpar->width;
        info.height = st->codecpar->height;
        info.videoCodec = avcodec_get_name(st->codecpar->codec_id);
        const AVRational rate = av_guess_frame_rate(format.get(), st, nullptr);
        info.videoFps = rate.num > 0 && rate.den > 0 ? av_q2d(rate) : 0.0;
        double duration = info.durationSeconds;
        if (st->duration != AV_NOPTS_VALUE && st->duration > 0) {
            duration = double(st->duration) * av_q2d(st->time_base);
        }
        if (st->nb_frames > 0) {
            info.videoFrameCount = st->nb_frames;
        } else if (info.videoFps > 0.0) {
            info.videoFrameCount = int64_t(std::llround(duration * info.videoFps));
        }
    }
    const int audio = ffmpeg::findBestStream(format.get(), AVMEDIA_TYPE_AUDIO);
    if (audio >= 0) {
        const AVCodecParameters* par = format->streams[audio]->codecpar;
        info.hasAudio = true;
        info.audioCodec = avcodec_get_name(par->codec_id);
        info.audioSampleRate = par->sample_rate;
        info.audioChannels = par->ch_layout.nb_channels;
    }
    return info;
}

}  // namespace ls
