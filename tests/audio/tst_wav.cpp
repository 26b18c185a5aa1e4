#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/audio/audiobuffer.h"
#include "tests/audiotestutil.h"

namespace ls {
namespace {

using ls::test::sine;
using ls::test::zeroCrossingHz;

std::string tmpDir() {
    const char* env = std::getenv("LS_TEST_TMP");
    std::string dir = env ? env : std::string(LS_BINARY_DIR) + "/test-tmp";
    dir += "/audio";
    std::filesystem::create_directories(dir);
    return dir;
}

void put16(std::vector<uint8_t>& v, uint16_t x) {
    v.push_back(uint8_t(x));
    v.push_back(uint8_t(x >> 8));
}
void put32(std::vector<uint8_t>& v, uint32_t x) {
    for (int i = 0; i < 4; ++i)
        v.push_back(uint8_t(x >> (8 * i)));
}
void putTag(std::vector<uint8_t>& v, const char* tag) {
    v.insert(v.end(), tag, tag + 4);
}

struct WavSpec {
    uint16_t tag = 1;
    uint16_t channels = 1;
    uint32_t rate = 16000;
    uint16_t bits = 16;
    bool extensible = false;
};

// A RIFF/WAVE file with the given fmt fields and raw data bytes.
std::vector<uint8_t> buildWav(const WavSpec& s, const std::vector<uint8_t>& data,
                              bool withFmt = true, bool withData = true) {
    std::vector<uint8_t> body;
    putTag(body, "WAVE");
    putTag(body, "LIST");  // an unrelated chunk first, odd-sized to exercise padding
    put32(body, 3);
    body.insert(body.end(), {'a', 'b', 'c', 0});
    if (withFmt) {
        putTag(body, "fmt ");
        put32(body, s.extensible ? 40 : 16);
        put16(body, s.extensible ? 0xFFFE : s.tag);
        put16(body, s.channels);
        put32(body, s.rate);
        put32(body, s.rate * s.channels * (s.bits / 8));
        put16(body, uint16_t(s.channels * (s.bits / 8)));
        put16(body, s.bits);
        if (s.extensible) {
            put16(body, 22);
            put16(body, s.bits);
            put32(body, 0);
            put16(body, s.tag);
            const uint8_t tail[14] = {0x00, 0x00, 0x00, 0x00, 0x10, 0x00, 0x80,
                                      0x00, 0x00, 0xAA, 0x00, 0x38, 0x9B, 0x71};
            body.insert(body.end(), tail, tail + 14);
        }
    }
    if (withData) {
        putTag(body, "data");
        put32(body, uint32_t(data.size()));
        body.insert(body.end(), data.begin(), data.end());
    }
    std::vector<uint8_t> out;
    putTag(out, "RIFF");
    put32(out, uint32_t(body.size()));
    out.insert(out.end(), body.begin(), body.end());
    return out;
}

void expectFormatError(const std::vector<uint8_t>& bytes, const std::string& needle,
                       ErrorCode code = ErrorCode::Format) {
    auto r = parseWav(bytes.data(), bytes.size(), "bad.wav");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, code) << r.error().message;
    EXPECT_NE(r.error().message.find("bad.wav"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
}

TEST(Wav, RoundTrip16BitPcm) {
    const AudioBuffer a = sine(440.0, 0.5, 22050);
    const std::string path = tmpDir() + "/roundtrip.wav";
    ASSERT_TRUE(writeWav(path, a).ok());
    EXPECT_EQ(std::filesystem::file_size(path), 44 + 2 * a.samples.size());
    auto r = readWav(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->sampleRate, 22050);
    ASSERT_EQ(r->samples.size(), a.samples.size());
    for (size_t i = 0; i < a.samples.size(); ++i) {
        ASSERT_NEAR(r->samples[i], a.samples[i], 1.0 / 32767.0) << i;
    }
}

TEST(Wav, WriteClipsOutOfRange) {
    AudioBuffer a;
    a.samples = {2.0f, -3.0f, 0.25f};
    const std::string path = tmpDir() + "/clip.wav";
    ASSERT_TRUE(writeWav(path, a).ok());
    auto r = readWav(path);
    ASSERT_TRUE(r.ok());
    EXPECT_NEAR(r->samples[0], 1.0f, 1e-4);
    EXPECT_NEAR(r->samples[1], -1.0f, 1e-4);
    EXPECT_NEAR(r->samples[2], 0.25f, 1e-4);
}

TEST(Wav, ReadsAllSampleFormats) {
    // Each format encodes the values 0.5 and -0.25.
    struct Case {
        WavSpec spec;
        std::vector<uint8_t> data;
    };
    std::vector<Case> cases;
    cases.push_back({{1, 1, 8000, 8}, {uint8_t(128 + 64), uint8_t(128 - 32)}});
    {
        std::vector<uint8_t> d;
        put16(d, uint16_t(int16_t(16384)));
        put16(d, uint16_t(int16_t(-8192)));
        cases.push_back({{1, 1, 8000, 16}, d});
    }
    cases.push_back({{1, 1, 8000, 24}, {0x00, 0x00, 0x40, 0x00, 0x00, 0xE0}});
    {
        std::vector<uint8_t> d;
        put32(d, uint32_t(int32_t(1) << 30));
        put32(d, uint32_t(-(int32_t(1) << 29)));
        cases.push_back({{1, 1, 8000, 32}, d});
    }
    {
        std::vector<uint8_t> d;
        for (float f : {0.5f, -0.25f}) {
            uint32_t u;
            std::memcpy(&u, &f, 4);
            put32(d, u);
        }
        cases.push_back({{3, 1, 8000, 32}, d});
        cases.push_back({{3, 1, 8000, 32, true}, d});  // WAVE_FORMAT_EXTENSIBLE float
    }
    {
        std::vector<uint8_t> d;
        for (double f : {0.5, -0.25}) {
            uint64_t u;
            std::memcpy(&u, &f, 8);
            put32(d, uint32_t(u));
            put32(d, uint32_t(u >> 32));
        }
        cases.push_back({{3, 1, 8000, 64}, d});
    }
    {
        std::vector<uint8_t> d;
        put16(d, uint16_t(int16_t(16384)));
        put16(d, uint16_t(int16_t(-8192)));
        cases.push_back({{1, 1, 8000, 16, true}, d});  // WAVE_FORMAT_EXTENSIBLE PCM
    }
    for (const Case& c : cases) {
        SCOPED_TRACE("tag " + std::to_string(c.spec.tag) + " bits " + std::to_string(c.spec.bits) +
                     (c.spec.extensible ? " extensible" : ""));
        const auto bytes = buildWav(c.spec, c.data);
        auto r = parseWav(bytes.data(), bytes.size(), "x.wav");
        ASSERT_TRUE(r.ok()) << r.error().message;
        EXPECT_EQ(r->sampleRate, 8000);
        ASSERT_EQ(r->samples.size(), 2u);
        EXPECT_NEAR(r->samples[0], 0.5f, 1e-6);
        EXPECT_NEAR(r->samples[1], -0.25f, 1e-6);
    }
}

TEST(Wav, DownmixesChannelsByAveraging) {
    WavSpec spec{1, 3, 16000, 16};
    std::vector<uint8_t> d;
    // Two frames of three channels.
    for (int16_t v : {16384, 0, -16384, 3000, 3000, 3000})
        put16(d, uint16_t(v));
    const auto bytes = buildWav(spec, d);
    auto r = parseWav(bytes.data(), bytes.size(), "multi.wav");
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_EQ(r->samples.size(), 2u);
    EXPECT_NEAR(r->samples[0], 0.0f, 1e-6);
    EXPECT_NEAR(r->samples[1], 3000.0f / 32768.0f, 1e-6);
}

TEST(Wav, BadFilesGiveNamedErrors) {
    const std::vector<uint8_t> data(16, 0);
    const WavSpec ok{};
    const auto good = buildWav(ok, data);
    ASSERT_TRUE(parseWav(good.data(), good.size(), "good.wav").ok());

    {
        SCOPED_TRACE("too short");
        expectFormatError(std::vector<uint8_t>(good.begin(), good.begin() + 6), "truncated");
    }
    {
        SCOPED_TRACE("truncated data");
        expectFormatError(std::vector<uint8_t>(good.begin(), good.end() - 5), "truncated");
    }
    {
        SCOPED_TRACE("bad RIFF magic");
        auto b = good;
        std::memcpy(b.data(), "RIFX", 4);
        expectFormatError(b, "RIFX");
    }
    {
        SCOPED_TRACE("bad WAVE magic");
        auto b = good;
        std::memcpy(b.data() + 8, "AVI ", 4);
        expectFormatError(b, "'WAVE'");
    }
    {
        SCOPED_TRACE("missing fmt");
        expectFormatError(buildWav(ok, data, false, true), "'fmt '");
    }
    {
        SCOPED_TRACE("missing data");
        expectFormatError(buildWav(ok, data, true, false), "missing chunk 'data'");
    }
    {
        SCOPED_TRACE("chunk size lying");
        auto b = good;
        // data chunk size is the last size field: claim 1000 bytes, keep the RIFF size honest.
        const size_t dataSizeAt = b.size() - data.size() - 4;
        b[dataSizeAt] = 0xE8;
        b[dataSizeAt + 1] = 0x03;
        expectFormatError(b, "declares 1000 bytes");
    }
    {
        SCOPED_TRACE("zero channels");
        WavSpec s = ok;
        s.channels = 0;
        expectFormatError(buildWav(s, data), "channels");
    }
    {
        SCOPED_TRACE("unsupported format tag");
        WavSpec s = ok;
        s.tag = 0x0055;  // MPEG layer 3
        expectFormatError(buildWav(s, data), "0x0055", ErrorCode::Unsupported);
    }
    {
        SCOPED_TRACE("unsupported bit depth");
        WavSpec s = ok;
        s.bits = 12;
        expectFormatError(buildWav(s, data), "bits per sample", ErrorCode::Unsupported);
    }
    {
        SCOPED_TRACE("partial frame");
        WavSpec s = ok;
        s.channels = 2;
        expectFormatError(buildWav(s, std::vector<uint8_t>(14, 0)), "block align");
    }
}

TEST(Wav, MissingFileIsIoError) {
    auto r = readWav(tmpDir() + "/does-not-exist.wav");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::Io);
    EXPECT_NE(r.error().message.find("does-not-exist.wav"), std::string::npos);
}

TEST(Resample, DownsamplePreservesToneAndLength) {
    const AudioBuffer a = sine(1000.0, 1.0, 44100);
    const AudioBuffer b = resampleAudio(a, 16000);
    EXPECT_EQ(b.sampleRate, 16000);
    EXPECT_NEAR(double(b.samples.size()), 16000.0, 1.0);
    EXPECT_NEAR(zeroCrossingHz(b), 1000.0, 2.0);
    // Away from the edges the tone keeps its amplitude and phase.
    double maxErr = 0.0;
    for (size_t i = 200; i + 200 < b.samples.size(); ++i) {
        const double want = 0.5 * std::sin(2.0 * M_PI * 1000.0 * double(i) / 16000.0);
        maxErr = std::max(maxErr, std::abs(double(b.samples[i]) - want));
    }
    EXPECT_LT(maxErr, 5e-3);
}

TEST(Resample, RemovesContentAboveNewNyquist) {
    const AudioBuffer a = sine(11000.0, 1.0, 44100);  // would alias to 5 kHz at 16 kHz
    const AudioBuffer b = resampleAudio(a, 16000);
    double energy = 0.0;
    for (size_t i = 200; i + 200 < b.samples.size(); ++i)
        energy += double(b.samples[i]) * b.samples[i];
    const double rms = std::sqrt(energy / double(b.samples.size() - 400));
    EXPECT_LT(rms, 1e-3);
}

TEST(Resample, UpsampleAndIdentity) {
    const AudioBuffer a = sine(300.0, 0.5, 16000);
    const AudioBuffer up = resampleAudio(a, 48000);
    EXPECT_EQ(up.samples.size(), a.samples.size() * 3);
    for (size_t i = 300; i + 300 < a.samples.size(); ++i) {
        ASSERT_NEAR(up.samples[3 * i], a.samples[i], 2e-3) << i;
    }
    const AudioBuffer same = resampleAudio(a, 16000);
    EXPECT_EQ(same.samples, a.samples);
    EXPECT_TRUE(resampleAudio(AudioBuffer{}, 8000).samples.empty());
    // An awkward ratio takes the untabulated path.
    const AudioBuffer odd = resampleAudio(a, 16001);
    EXPECT_NEAR(zeroCrossingHz(odd), 300.0, 3.0);
}

}  // namespace
}  // namespace ls
