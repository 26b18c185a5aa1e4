#pragma once

#include <string>
#include <vector>

#include "core/base/result.h"

namespace ls {

inline constexpr int kModelSampleRate = 16000;

// Mono audio as float samples in [-1, 1].
struct AudioBuffer {
    int sampleRate = kModelSampleRate;
    std::vector<float> samples;

    double durationSeconds() const {
        return sampleRate > 0 ? double(samples.size()) / sampleRate : 0.0;
    }
};

// RIFF/WAVE I/O without FFmpeg (the synthetic corpus and tests use it; core/media decodes
// everything else). Reads PCM 8/16/24/32-bit and IEEE float 32/64, any channel count (mixed
// down to mono). Errors name the file and the chunk or field at fault.
Result<AudioBuffer> readWav(const std::string& path);
Result<AudioBuffer> parseWav(const uint8_t* data, size_t size, const std::string& name);
// Writes 16-bit PCM mono, samples clipped to [-1, 1].
Status writeWav(const std::string& path, const AudioBuffer& audio);

// Band-limited resampling (windowed sinc) to `targetRate`.
AudioBuffer resampleAudio(const AudioBuffer& audio, int targetRate);

}  // namespace ls
