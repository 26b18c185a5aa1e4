#pragma once

#include <string>

#include "core/audio/audiobuffer.h"
#include "core/base/progress.h"
#include "core/base/result.h"

namespace ls {

// The longest speaker clip the studio and `listener-cli generate` take (decodeAudio's
// maxSeconds): memory grows linearly with the clip (about 0.9 GB in the studio for 30 minutes,
// docs/robustness.md), so a 10-hour recording is refused with a message rather than run into
// an out-of-memory kill.
constexpr double kMaxClipSeconds = 3 * 3600.0;

// Decodes the best audio stream of any file FFmpeg reads (mp4, mkv, webm, wav, mp3, flac, ...)
// to mono float at `sampleRate` Hz: channels are averaged with equal weights (as readWav
// does), then resampled with libswresample. Reports progress in milliseconds of audio.
// Errors (all name the file):
//   Io        the file is missing or unreadable
//   NotFound  the file has no audio stream ("x.mp4: no audio stream (found: 1 video stream)")
//   Format    the file is not media, is truncated (decoded audio much shorter than the stream
//             says) or corrupt (no packet decodes, or many fail)
//   Unsupported  no decoder for the codec
//   InvalidArgument  sampleRate <= 0
//   Cancelled    progress.isCancelled() became true
//   Unsupported  `maxSeconds` > 0 and the audio is longer (refused before decoding when the
//                container states its duration, else once that much is decoded)
Result<AudioBuffer> decodeAudio(const std::string& path, int sampleRate = kModelSampleRate,
                                Progress& progress = nullProgress(), double maxSeconds = 0.0);

}  // namespace ls
