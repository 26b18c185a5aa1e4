#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/audio/waveformpyramid.h"

namespace ls {
namespace {

using MinMax = std::pair<float, float>;

// The documented bucket split, computed from raw samples.
std::vector<MinMax> bruteEnvelope(const std::vector<float>& x, int64_t begin, int64_t end,
                                  int buckets) {
    std::vector<MinMax> out(size_t(buckets), {0.0f, 0.0f});
    const int64_t n = int64_t(x.size());
    begin = std::clamp<int64_t>(begin, 0, n);
    end = std::clamp<int64_t>(end, 0, n);
    if (begin >= end)
        return out;
    for (int b = 0; b < buckets; ++b) {
        int64_t lo = begin + (end - begin) * b / buckets;
        int64_t hi = begin + (end - begin) * (b + 1) / buckets;
        if (hi <= lo)
            hi = lo + 1;
        auto [mn, mx] = std::minmax_element(x.begin() + lo, x.begin() + hi);
        out[size_t(b)] = {*mn, *mx};
    }
    return out;
}

AudioBuffer randomAudio(size_t n, unsigned seed) {
    std::mt19937 gen(seed);
    std::normal_distribution<float> dist(0.0f, 0.3f);
    AudioBuffer a;
    a.samples.resize(n);
    for (float& s : a.samples)
        s = dist(gen);
    return a;
}

TEST(WaveformPyramid, LevelsHalveUntilOneBucket) {
    const AudioBuffer a = randomAudio(100000, 1);
    WaveformPyramid p(a, 32);
    EXPECT_EQ(p.sampleCount(), 100000);
    EXPECT_EQ(p.sampleRate(), 16000);
    // 3125 base buckets -> 1: ceil(log2(3125)) + 1 levels.
    EXPECT_EQ(p.levels(), 13);
    EXPECT_EQ(WaveformPyramid().levels(), 0);
}

TEST(WaveformPyramid, EnvelopeEqualsBruteForceOnRandomRanges) {
    for (size_t n : {size_t(1), size_t(31), size_t(1000), size_t(123457)}) {
        const AudioBuffer a = randomAudio(n, unsigned(n));
        for (int base : {1, 7, 32}) {
            WaveformPyramid p(a, base);
            std::mt19937 gen(unsigned(n * 31 + base));
            std::uniform_int_distribution<int64_t> pos(-10, int64_t(n) + 10);
            std::uniform_int_distribution<int> nb(1, 600);
            for (int trial = 0; trial < 200; ++trial) {
                int64_t b = pos(gen), e = pos(gen);
                if (trial % 3 == 0 && b > e)
                    std::swap(b, e);
                const int buckets = nb(gen);
                ASSERT_EQ(p.envelope(b, e, buckets), bruteEnvelope(a.samples, b, e, buckets))
                    << "n " << n << " base " << base << " [" << b << ", " << e << ") x " << buckets;
            }
            // The whole signal in one bucket is the global min/max.
            const auto all = p.envelope(0, int64_t(n), 1);
            auto [mn, mx] = std::minmax_element(a.samples.begin(), a.samples.end());
            EXPECT_EQ(all[0], MinMax(*mn, *mx));
        }
    }
}

TEST(WaveformPyramid, EmptyRangesGiveZeros) {
    WaveformPyramid p(randomAudio(500, 3));
    EXPECT_TRUE(p.envelope(0, 500, 0).empty());
    const auto empty = p.envelope(200, 100, 4);
    ASSERT_EQ(empty.size(), 4u);
    for (const MinMax& v : empty)
        EXPECT_EQ(v, MinMax(0.0f, 0.0f));
    const auto outside = p.envelope(600, 900, 2);
    for (const MinMax& v : outside)
        EXPECT_EQ(v, MinMax(0.0f, 0.0f));
    WaveformPyramid none(AudioBuffer{});
    EXPECT_EQ(none.envelope(0, 10, 3), std::vector<MinMax>(3, MinMax(0.0f, 0.0f)));
}

}  // namespace
}  // namespace ls
