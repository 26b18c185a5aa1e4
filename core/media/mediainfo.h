#pragma once

#include <cstdint>
#include <string>

#include "core/base/result.h"

namespace ls {

// What a media file holds, as FFmpeg's demuxer reports it. Fields of an absent stream kind are
// zero / empty.
struct MediaInfo {
    std::string path;
    std::string container;         // FFmpeg's demuxer name, e.g. "mov,mp4,m4a,3gp,3g2,mj2", "wav"
    double durationSeconds = 0.0;  // of the whole file; 0 when unknown
    bool hasAudio = false;
    bool hasVideo = false;  // cover art (attached pictures) does not count as video
    int width = 0;          // of the best video stream, pixels
    int height = 0;
    double videoFps = 0.0;
    int64_t videoFrameCount = 0;  // exact where the container says so, else duration * fps
    std::string videoCodec;       // FFmpeg codec names, e.g. "h264", "aac"
    std::string audioCodec;
    int audioSampleRate = 0;  // of the best audio stream, Hz
    int audioChannels = 0;
};

// Opens the file and reads stream information (no decoding beyond FFmpeg's probing).
// Errors: Io when the file is missing or unreadable; Format when FFmpeg cannot read it;
// each message names the file.
Result<MediaInfo> probeMedia(const std::string& path);

}  // namespace ls
