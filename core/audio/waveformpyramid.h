#pragma once

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "core/audio/audiobuffer.h"

namespace ls {

// Min/max envelope of a waveform at successive halvings, for drawing at any zoom: level 0 has
// one (min, max) pair per `baseBucket` samples, level k per baseBucket * 2^k samples.
class WaveformPyramid final {
public:
    WaveformPyramid() = default;
    // Copies the samples.
    explicit WaveformPyramid(const AudioBuffer& audio, int baseBucket = 32);
    // Shares them (a long clip's audio is ~115 MB per half hour).
    explicit WaveformPyramid(std::shared_ptr<const AudioBuffer> audio, int baseBucket = 32);

    int sampleRate() const { return m_sampleRate; }
    int64_t sampleCount() const { return m_sampleCount; }
    int levels() const { return static_cast<int>(m_levels.size()); }

    // `buckets` (min, max) pairs covering samples [begin, end), each the exact min/max of its
    // range (computed from the coarsest level whose bucket fits, then from raw samples at the
    // edges). Bucket b covers [begin + span*b/buckets, begin + span*(b+1)/buckets); when that is
    // empty (more buckets than samples) it shows the one sample at its start. The range is
    // clamped to [0, sampleCount()); empty ranges give (0, 0) in every bucket.
    std::vector<std::pair<float, float>> envelope(int64_t begin, int64_t end, int buckets) const;

private:
    std::pair<float, float> rangeMinMax(int64_t begin, int64_t end) const;

    int m_sampleRate = 0;
    int64_t m_sampleCount = 0;
    int m_baseBucket = 32;
    std::shared_ptr<const AudioBuffer> m_audio;
    std::vector<std::vector<std::pair<float, float>>> m_levels;
};

}  // namespace ls
