#include "core/audio/waveformpyramid.h"

#include <algorithm>

namespace ls {

namespace {

using MinMax = std::pair<float, float>;

void merge(MinMax& acc, const MinMax& v) {
    acc.first = std::min(acc.first, v.first);
    acc.second = std::max(acc.second, v.second);
}

}  // namespace

WaveformPyramid::WaveformPyramid(const AudioBuffer& audio, int baseBucket)
    : WaveformPyramid(std::make_shared<const AudioBuffer>(audio), baseBucket) {}

WaveformPyramid::WaveformPyramid(std::shared_ptr<const AudioBuffer> audio, int baseBucket)
    : m_sampleRate(audio ? audio->sampleRate : 0),
      m_sampleCount(audio ? int64_t(audio->samples.size()) : 0),
      m_baseBucket(std::max(1, baseBucket)),
      m_audio(std::move(audio)) {
    if (m_sampleCount == 0)
        return;
    const std::vector<float>& samples = m_audio->samples;
    const int64_t base = m_baseBucket;
    std::vector<MinMax> level(size_t((m_sampleCount + base - 1) / base));
    for (size_t b = 0; b < level.size(); ++b) {
        const int64_t begin = int64_t(b) * base;
        const int64_t end = std::min(m_sampleCount, begin + base);
        auto [lo, hi] = std::minmax_element(samples.begin() + begin, samples.begin() + end);
        level[b] = {*lo, *hi};
    }
    m_levels.push_back(std::move(level));
    while (m_levels.back().size() > 1) {
        const std::vector<MinMax>& fine = m_levels.back();
        std::vector<MinMax> coarse((fine.size() + 1) / 2);
        for (size_t b = 0; b < coarse.size(); ++b) {
            coarse[b] = fine[2 * b];
            if (2 * b + 1 < fine.size())
                merge(coarse[b], fine[2 * b + 1]);
        }
        m_levels.push_back(std::move(coarse));
    }
}

std::pair<float, float> WaveformPyramid::rangeMinMax(int64_t begin, int64_t end) const {
    // Raw samples up to the first and back to the last base-bucket boundary, then climb the
    // levels taking the odd bucket at each edge: O(baseBucket + log n) per range.
    MinMax acc{m_audio->samples[size_t(begin)], m_audio->samples[size_t(begin)]};
    const int64_t base = m_baseBucket;
    int64_t lo = begin, hi = end;
    while (lo < hi && lo % base != 0) {
        merge(acc, {m_audio->samples[size_t(lo)], m_audio->samples[size_t(lo)]});
        ++lo;
    }
    while (hi > lo && hi % base != 0) {
        --hi;
        merge(acc, {m_audio->samples[size_t(hi)], m_audio->samples[size_t(hi)]});
    }
    int64_t i = lo / base, j = hi / base;  // buckets [i, j) of level 0
    for (size_t k = 0; k < m_levels.size() && i < j; ++k) {
        const std::vector<MinMax>& level = m_levels[k];
        if (k + 1 == m_levels.size()) {
            for (int64_t b = i; b < j; ++b)
                merge(acc, level[size_t(b)]);
            break;
        }
        if (i & 1)
            merge(acc, level[size_t(i++)]);
        if (j & 1)
            merge(acc, level[size_t(--j)]);
        i /= 2;
        j /= 2;
    }
    return acc;
}

std::vector<std::pair<float, float>> WaveformPyramid::envelope(int64_t begin, int64_t end,
                                                               int buckets) const {
    if (buckets <= 0)
        return {};
    std::vector<MinMax> out(size_t(buckets), MinMax{0.0f, 0.0f});
    begin = std::clamp<int64_t>(begin, 0, m_sampleCount);
    end = std::clamp<int64_t>(end, 0, m_sampleCount);
    if (begin >= end)
        return out;
    const int64_t span = end - begin;
    for (int b = 0; b < buckets; ++b) {
        int64_t lo = begin + span * b / buckets;
        int64_t hi = begin + span * (b + 1) / buckets;
        // Zoomed in past one sample per bucket: show the sample under the bucket.
        if (hi <= lo)
            hi = std::min(end, lo + 1);
        out[size_t(b)] = rangeMinMax(lo, hi);
    }
    return out;
}

}  // namespace ls
