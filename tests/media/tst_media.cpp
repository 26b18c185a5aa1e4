// Media decoding against tiny fixtures made at test time with the ffmpeg CLI.

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/media/audiodecoder.h"
#include "core/media/mediainfo.h"
#include "core/media/videoreader.h"
#include "tests/audiotestutil.h"

namespace ls {
namespace {

using ls::test::sine;
using ls::test::zeroCrossingHz;

namespace fs = std::filesystem;

bool haveFfmpeg() {
    static const bool have = std::system("ffmpeg -version >/dev/null 2>&1") == 0;
    return have;
}

std::string fixtureDir() {
    const char* env = std::getenv("LS_TEST_TMP");
    std::string dir = env ? env : std::string(LS_BINARY_DIR) + "/test-tmp";
    dir += "/media-fixtures-v1";
    fs::create_directories(dir);
    return dir;
}

constexpr const char* kVideoSrc = "-f lavfi -i testsrc=size=64x48:rate=30";
constexpr const char* kToneSrc = "-f lavfi -i sine=frequency=440:sample_rate=44100";

// How each fixture is made: ffmpeg arguments between the inputs and the output name.
const std::map<std::string, std::string>& recipes() {
    static const std::map<std::string, std::string> r = {
        {"av.mp4", std::string(kVideoSrc) + " " + kToneSrc +
                       " -t 2 -c:v libx264 -g 12 -pix_fmt yuv420p -c:a aac -ac 2"},
        {"av-faststart.mp4", std::string(kVideoSrc) + " " + kToneSrc +
                                 " -t 2 -c:v libx264 -g 12 -pix_fmt yuv420p -c:a aac"
                                 " -movflags +faststart"},
        {"av.mkv",
         std::string(kVideoSrc) + " " + kToneSrc + " -t 2 -c:v mpeg4 -g 15 -bf 2 -q:v 4 -c:a flac"},
        {"av.webm", std::string(kVideoSrc) + " " + kToneSrc +
                        " -t 2 -c:v libvpx -g 15 -deadline realtime -cpu-used 8 -c:a libopus"},
        {"tone.wav", std::string(kToneSrc) + " -t 2 -ac 2 -c:a pcm_s16le"},
        {"tone.mp3", std::string(kToneSrc) + " -t 2 -c:a libmp3lame -b:a 128k"},
        {"tone.flac", std::string(kToneSrc) + " -t 2 -c:a flac"},
        {"video.ts", std::string(kVideoSrc) + " -t 2 -c:v libx264 -g 12 -pix_fmt yuv420p"},
        // Every 7th frame (index 3, 10, 17, ...) dropped: variable frame rate with gaps.
        {"vfr.mkv", std::string(kVideoSrc) +
                        " -t 2 -vf \"select='not(eq(mod(n\\,7)\\,3))'\" -fps_mode vfr"
                        " -c:v libx264 -g 12 -pix_fmt yuv420p"},
        {"video-only.mp4", std::string(kVideoSrc) + " -t 2 -c:v libx264 -g 12 -pix_fmt yuv420p"},
    };
    return r;
}

// Path of a fixture, made on first use. Written under a temporary name and renamed, so test
// processes running in parallel never see half a file.
std::string fixture(const std::string& name) {
    const std::string path = fixtureDir() + "/" + name;
    if (fs::exists(path))
        return path;
    const std::string tmp = fixtureDir() + "/tmp-" + std::to_string(getpid()) + "-" + name;
    const std::string cmd =
        "ffmpeg -nostdin -v error -y " + recipes().at(name) + " '" + tmp + "' >/dev/null 2>&1";
    if (std::system(cmd.c_str()) != 0) {
        ADD_FAILURE() << "fixture command failed: " << cmd;
        return path;
    }
    fs::rename(tmp, path);
    return path;
}

// A copy of `source` holding only its first `fraction` of bytes.
std::string truncatedCopy(const std::string& source, double fraction, const std::string& name) {
    const std::string path = fixtureDir() + "/" + name;
    std::ifstream in(source, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    bytes.resize(size_t(double(bytes.size()) * fraction));
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
    return path;
}

std::string garbageFile() {
    const std::string path = fixtureDir() + "/garbage.mp4";
    std::mt19937 gen(1234);
    std::vector<char> bytes(64 * 1024);
    for (char& c : bytes)
        c = char(gen() & 0xFF);
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
    return path;
}

#define REQUIRE_FFMPEG()                                    \
    do {                                                    \
        if (!haveFfmpeg())                                  \
            GTEST_SKIP() << "ffmpeg CLI not found on PATH"; \
    } while (0)

void expectError(const Error& e, ErrorCode code, const std::string& path) {
    EXPECT_EQ(e.code, code) << e.message;
    EXPECT_NE(e.message.find(path), std::string::npos) << e.message;
}

// ---------------------------------------------------------------------------------- audio

struct AudioCase {
    const char* file;
    float peak;  // lavfi's sine has amplitude 1/8; ffmpeg's -ac 2 upmix scales it by 1/sqrt(2)
};

class DecodeAudio : public testing::TestWithParam<AudioCase> {};

TEST_P(DecodeAudio, MonoAtModelRateWithRightDurationAndPitch) {
    REQUIRE_FFMPEG();
    const std::string path = fixture(GetParam().file);
    auto audio = decodeAudio(path);
    ASSERT_TRUE(audio.ok()) << audio.error().message;
    EXPECT_EQ(audio->sampleRate, 16000);
    EXPECT_NEAR(audio->durationSeconds(), 2.0, 0.05);
    EXPECT_NEAR(zeroCrossingHz(*audio), 440.0, 440.0 * 0.02);
    // Averaging identical channels keeps their amplitude.
    float peak = 0.0f;
    for (float s : audio->samples)
        peak = std::max(peak, std::abs(s));
    EXPECT_NEAR(peak, GetParam().peak, 0.01f);
}

INSTANTIATE_TEST_SUITE_P(Formats, DecodeAudio,
                         testing::Values(AudioCase{"av.mp4", 0.0884f}, AudioCase{"av.mkv", 0.125f},
                                         AudioCase{"av.webm", 0.125f},
                                         AudioCase{"tone.wav", 0.0884f},
                                         AudioCase{"tone.mp3", 0.125f},
                                         AudioCase{"tone.flac", 0.125f}),
                         [](const testing::TestParamInfo<AudioCase>& info) {
                             std::string name = info.param.file;
                             for (char& c : name) {
                                 if (!std::isalnum(static_cast<unsigned char>(c)))
                                     c = '_';
                             }
                             return name;
                         });

TEST(DecodeAudioErrors, AgreesWithReadWavAndResampleAudio) {
    REQUIRE_FFMPEG();
    // Stereo 44.1 kHz: both paths average the channels and resample to 16 kHz.
    const std::string path = fixture("tone.wav");
    auto decoded = decodeAudio(path);
    ASSERT_TRUE(decoded.ok()) << decoded.error().message;
    auto wav = readWav(path);
    ASSERT_TRUE(wav.ok()) << wav.error().message;
    const AudioBuffer ours = resampleAudio(*wav, 16000);
    ASSERT_EQ(decoded->samples.size(), ours.samples.size());
    EXPECT_EQ(decoded->samples.size(), 32000u);
    float maxDiff = 0.0f;
    for (size_t i = 100; i + 100 < ours.samples.size(); ++i) {
        maxDiff = std::max(maxDiff, std::abs(decoded->samples[i] - ours.samples[i]));
    }
    EXPECT_LT(maxDiff, 1e-4f);
}

TEST(DecodeAudioErrors, OtherRateAndProgress) {
    REQUIRE_FFMPEG();
    int updates = 0;
    int64_t lastDone = -1, lastTotal = 0;
    CallbackProgress progress([&](int64_t done, int64_t total, std::string_view) {
        ++updates;
        lastDone = done;
        lastTotal = total;
    });
    auto audio = decodeAudio(fixture("tone.flac"), 8000, progress);
    ASSERT_TRUE(audio.ok()) << audio.error().message;
    EXPECT_EQ(audio->sampleRate, 8000);
    EXPECT_NEAR(audio->durationSeconds(), 2.0, 0.05);
    EXPECT_GE(updates, 2);
    EXPECT_EQ(lastDone, lastTotal);
}

TEST(DecodeAudioErrors, Cancelled) {
    REQUIRE_FFMPEG();
    CallbackProgress progress([](int64_t, int64_t, std::string_view) {});
    progress.cancel();
    auto audio = decodeAudio(fixture("tone.wav"), 16000, progress);
    ASSERT_FALSE(audio.ok());
    EXPECT_EQ(audio.error().code, ErrorCode::Cancelled);
}

TEST(DecodeAudioErrors, NoAudioStreamIsNotFound) {
    REQUIRE_FFMPEG();
    const std::string path = fixture("video-only.mp4");
    auto audio = decodeAudio(path);
    ASSERT_FALSE(audio.ok());
    expectError(audio.error(), ErrorCode::NotFound, path);
    EXPECT_NE(audio.error().message.find("no audio stream (found: 1 video stream)"),
              std::string::npos)
        << audio.error().message;
}

TEST(DecodeAudioErrors, MissingFileIsIo) {
    const std::string path = fixtureDir() + "/nope.mp4";
    auto audio = decodeAudio(path);
    ASSERT_FALSE(audio.ok());
    expectError(audio.error(), ErrorCode::Io, path);
    EXPECT_FALSE(probeMedia(path).ok());
    auto video = VideoReader::open(path);
    ASSERT_FALSE(video.ok());
    expectError(video.error(), ErrorCode::Io, path);
}

TEST(DecodeAudioErrors, TruncatedAndGarbageAreFormatErrors) {
    REQUIRE_FFMPEG();
    const std::vector<std::string> bad = {
        truncatedCopy(fixture("av.mp4"), 0.5, "half.mp4"),
        truncatedCopy(fixture("av-faststart.mp4"), 0.5, "half-faststart.mp4"),
        truncatedCopy(fixture("tone.wav"), 0.5, "half.wav"),
        garbageFile(),
    };
    for (const std::string& path : bad) {
        SCOPED_TRACE(path);
        auto audio = decodeAudio(path);
        ASSERT_FALSE(audio.ok()) << "decoded " << audio->durationSeconds() << " s";
        expectError(audio.error(), ErrorCode::Format, path);
    }
    const std::string text = fixtureDir() + "/notes.mp4";
    std::ofstream(text) << "this is not a video\n";
    auto audio = decodeAudio(text);
    ASSERT_FALSE(audio.ok());
    expectError(audio.error(), ErrorCode::Format, text);
    const std::string empty = fixtureDir() + "/empty.mp4";
    std::ofstream{empty};
    auto none = decodeAudio(empty);
    ASSERT_FALSE(none.ok());
    expectError(none.error(), ErrorCode::Format, empty);
}

// ------------------------------------------------------------------------------ mediainfo

TEST(ProbeMedia, DescribesStreams) {
    REQUIRE_FFMPEG();
    auto info = probeMedia(fixture("av.mp4"));
    ASSERT_TRUE(info.ok()) << info.error().message;
    EXPECT_NE(info->container.find("mp4"), std::string::npos) << info->container;
    EXPECT_TRUE(info->hasAudio);
    EXPECT_TRUE(info->hasVideo);
    EXPECT_EQ(info->width, 64);
    EXPECT_EQ(info->height, 48);
    EXPECT_DOUBLE_EQ(info->videoFps, 30.0);
    EXPECT_EQ(info->videoFrameCount, 60);
    EXPECT_EQ(info->videoCodec, "h264");
    EXPECT_EQ(info->audioCodec, "aac");
    EXPECT_EQ(info->audioSampleRate, 44100);
    EXPECT_EQ(info->audioChannels, 2);
    EXPECT_NEAR(info->durationSeconds, 2.0, 0.1);

    auto wav = probeMedia(fixture("tone.wav"));
    ASSERT_TRUE(wav.ok()) << wav.error().message;
    EXPECT_EQ(wav->container, "wav");
    EXPECT_TRUE(wav->hasAudio);
    EXPECT_FALSE(wav->hasVideo);
    EXPECT_EQ(wav->audioCodec, "pcm_s16le");
    EXPECT_EQ(wav->width, 0);

    auto webm = probeMedia(fixture("av.webm"));
    ASSERT_TRUE(webm.ok()) << webm.error().message;
    EXPECT_EQ(webm->videoCodec, "vp8");
    EXPECT_EQ(webm->audioCodec, "opus");
    EXPECT_NEAR(double(webm->videoFrameCount), 60.0, 1.0);

    const std::string garbage = garbageFile();
    auto bad = probeMedia(garbage);
    ASSERT_FALSE(bad.ok());
    expectError(bad.error(), ErrorCode::Format, garbage);
}

// ---------------------------------------------------------------------------- VideoReader

std::vector<VideoFrame> readAll(VideoReader& reader) {
    std::vector<VideoFrame> frames;
    for (;;) {
        auto f = reader.readNext();
        if (!f.ok()) {
            EXPECT_EQ(f.error().code, ErrorCode::NotFound) << f.error().message;
            break;
        }
        frames.push_back(std::move(f).value());
        if (frames.size() > 10000)
            break;
    }
    return frames;
}

class VideoReaderTest : public testing::TestWithParam<const char*> {};

TEST_P(VideoReaderTest, SequentialFramesAreCountedAndTimed) {
    REQUIRE_FFMPEG();
    auto reader = VideoReader::open(fixture(GetParam()));
    ASSERT_TRUE(reader.ok()) << reader.error().message;
    EXPECT_EQ(reader->width(), 64);
    EXPECT_EQ(reader->height(), 48);
    EXPECT_DOUBLE_EQ(reader->fps(), 30.0);
    EXPECT_NEAR(reader->durationSeconds(), 2.0, 0.1);
    const std::vector<VideoFrame> frames = readAll(*reader);
    ASSERT_EQ(int64_t(frames.size()), 60);
    EXPECT_NEAR(double(reader->frameCount()), 60.0, 1.0);
    for (size_t i = 0; i < frames.size(); ++i) {
        EXPECT_EQ(frames[i].index, int64_t(i));
        EXPECT_NEAR(frames[i].timestampSeconds, double(i) / 30.0, 1e-3);
        ASSERT_EQ(frames[i].rgb.size(), 64u * 48u * 3u);
        if (i > 0) {
            EXPECT_NE(frames[i].rgb, frames[i - 1].rgb) << "frames " << i - 1 << ", " << i;
        }
    }
    // Reading past the end keeps answering NotFound.
    auto after = reader->readNext();
    ASSERT_FALSE(after.ok());
    EXPECT_EQ(after.error().code, ErrorCode::NotFound);
}

TEST_P(VideoReaderTest, FrameAtMatchesSequentialDecode) {
    REQUIRE_FFMPEG();
    const std::string path = fixture(GetParam());
    auto sequential = VideoReader::open(path);
    ASSERT_TRUE(sequential.ok()) << sequential.error().message;
    const std::vector<VideoFrame> frames = readAll(*sequential);
    ASSERT_EQ(frames.size(), 60u);

    auto reader = VideoReader::open(path);
    ASSERT_TRUE(reader.ok());
    std::mt19937 gen(42);
    std::uniform_int_distribution<int64_t> pick(0, 59);
    std::vector<int64_t> targets = {0, 59, 13, 12, 11, 30, 31, 1, 58, 24};
    for (int i = 0; i < 20; ++i)
        targets.push_back(pick(gen));
    for (int64_t k : targets) {
        auto f = reader->frameAt(k);
        ASSERT_TRUE(f.ok()) << "frame " << k << ": " << f.error().message;
        EXPECT_EQ(f->index, k);
        EXPECT_NEAR(f->timestampSeconds, double(k) / 30.0, 1e-3);
        EXPECT_TRUE(f->rgb == frames[size_t(k)].rgb) << "frame " << k << " differs";
    }
}

TEST_P(VideoReaderTest, SeekBackwardThenReadOn) {
    REQUIRE_FFMPEG();
    const std::string path = fixture(GetParam());
    auto sequential = VideoReader::open(path);
    ASSERT_TRUE(sequential.ok());
    const std::vector<VideoFrame> frames = readAll(*sequential);
    ASSERT_EQ(frames.size(), 60u);

    auto reader = VideoReader::open(path);
    ASSERT_TRUE(reader.ok());
    ASSERT_TRUE(reader->frameAt(50).ok());
    auto back = reader->frameAt(3);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_TRUE(back->rgb == frames[3].rgb);
    for (int64_t k = 4; k < 8; ++k) {
        auto next = reader->readNext();
        ASSERT_TRUE(next.ok()) << next.error().message;
        EXPECT_EQ(next->index, k);
        EXPECT_TRUE(next->rgb == frames[size_t(k)].rgb) << k;
    }
    auto byTime = reader->frameAtTime(20.0 / 30.0);
    ASSERT_TRUE(byTime.ok()) << byTime.error().message;
    EXPECT_EQ(byTime->index, 20);
    EXPECT_TRUE(byTime->rgb == frames[20].rgb);
    auto mid = reader->frameAtTime(20.5 / 30.0);
    ASSERT_TRUE(mid.ok());
    EXPECT_EQ(mid->index, 20);

    auto past = reader->frameAt(60);
    ASSERT_FALSE(past.ok());
    expectError(past.error(), ErrorCode::NotFound, path);
    auto negative = reader->frameAt(-1);
    ASSERT_FALSE(negative.ok());
    EXPECT_EQ(negative.error().code, ErrorCode::InvalidArgument);
    // Still usable after the errors.
    auto again = reader->frameAt(0);
    ASSERT_TRUE(again.ok()) << again.error().message;
    EXPECT_TRUE(again->rgb == frames[0].rgb);
}

INSTANTIATE_TEST_SUITE_P(Containers, VideoReaderTest,
                         testing::Values("av.mp4", "av.mkv", "av.webm", "video.ts",
                                         "video-only.mp4"),
                         [](const testing::TestParamInfo<const char*>& info) {
                             std::string name = info.param;
                             for (char& c : name) {
                                 if (!std::isalnum(static_cast<unsigned char>(c)))
                                     c = '_';
                             }
                             return name;
                         });

TEST(VideoReaderErrors, NoVideoStreamAndBadFiles) {
    REQUIRE_FFMPEG();
    const std::string wav = fixture("tone.wav");
    auto r = VideoReader::open(wav);
    ASSERT_FALSE(r.ok());
    expectError(r.error(), ErrorCode::NotFound, wav);
    EXPECT_NE(r.error().message.find("no video stream (found: 1 audio stream)"), std::string::npos)
        << r.error().message;

    const std::string garbage = garbageFile();
    auto g = VideoReader::open(garbage);
    ASSERT_FALSE(g.ok());
    expectError(g.error(), ErrorCode::Format, garbage);

    const std::string half = truncatedCopy(fixture("av.mp4"), 0.5, "half-video.mp4");
    auto h = VideoReader::open(half);
    ASSERT_FALSE(h.ok());  // the index (moov) is at the end of the file
    expectError(h.error(), ErrorCode::Format, half);

    // With the index up front, opening works and reading stops with a named error.
    const std::string halfFast =
        truncatedCopy(fixture("av-faststart.mp4"), 0.5, "half-faststart-video.mp4");
    auto hf = VideoReader::open(halfFast);
    ASSERT_TRUE(hf.ok()) << hf.error().message;
    Error last;
    int frames = 0;
    for (;;) {
        auto f = hf->readNext();
        if (!f.ok()) {
            last = f.error();
            break;
        }
        ++frames;
        ASSERT_LT(frames, 1000);
    }
    EXPECT_LT(frames, 60);
    expectError(last, ErrorCode::Format, halfFast);
    auto seekPast = hf->frameAt(55);
    ASSERT_FALSE(seekPast.ok());
    EXPECT_NE(seekPast.error().message.find(halfFast), std::string::npos);
}

TEST(VideoReaderGaps, MissingIndicesGiveTheFrameOnScreen) {
    REQUIRE_FFMPEG();
    const std::string path = fixture("vfr.mkv");
    auto sequential = VideoReader::open(path);
    ASSERT_TRUE(sequential.ok()) << sequential.error().message;
    std::map<int64_t, std::vector<uint8_t>> byIndex;
    for (const VideoFrame& f : readAll(*sequential))
        byIndex[f.index] = f.rgb;
    ASSERT_EQ(byIndex.size(), 60u - 9u);
    ASSERT_EQ(byIndex.count(3), 0u);
    ASSERT_EQ(byIndex.count(4), 1u);

    auto reader = VideoReader::open(path);
    ASSERT_TRUE(reader.ok());
    // (requested, expected): a missing index shows the frame before it, whether reached by
    // decoding forward (2 -> 3) or by seeking (45, 17, 24 after 23).
    const std::vector<std::pair<int64_t, int64_t>> cases = {
        {2, 2}, {3, 2}, {4, 4}, {10, 9}, {9, 9}, {11, 11}, {45, 44}, {17, 16}, {23, 23}, {24, 23}};
    for (auto [want, got] : cases) {
        auto f = reader->frameAt(want);
        ASSERT_TRUE(f.ok()) << want << ": " << f.error().message;
        EXPECT_EQ(f->index, got) << "frameAt(" << want << ")";
        EXPECT_TRUE(f->rgb == byIndex[got]) << "frameAt(" << want << ")";
    }
}

TEST(VideoReaderErrors, DamagedBytesNeverCrash) {
    REQUIRE_FFMPEG();
    // Random byte damage in the middle of real files: any outcome but a crash or a hang.
    std::mt19937 gen(99);
    for (const char* name : {"av.mp4", "av.mkv", "av.webm", "video.ts"}) {
        std::ifstream in(fixture(name), std::ios::binary);
        const std::vector<char> original((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
        for (int trial = 0; trial < 6; ++trial) {
            std::vector<char> bytes = original;
            std::uniform_int_distribution<size_t> at(64, bytes.size() - 1);
            for (int k = 0; k < 20 * (trial + 1); ++k)
                bytes[at(gen)] = char(gen() & 0xFF);
            const std::string path =
                fixtureDir() + "/damaged-" + std::to_string(trial) + "-" + name;
            std::ofstream(path, std::ios::binary)
                .write(bytes.data(), std::streamsize(bytes.size()));
            SCOPED_TRACE(path);
            auto audio = decodeAudio(path);
            if (!audio.ok()) {
                EXPECT_NE(audio.error().message.find(path), std::string::npos);
            }
            auto reader = VideoReader::open(path);
            if (!reader.ok())
                continue;
            int frames = 0;
            while (reader->readNext().ok())
                ASSERT_LT(++frames, 1000);
            for (int64_t k : {40, 5, 0})
                (void)reader->frameAt(k);
        }
    }
}

TEST(VideoReaderErrors, MoveOnly) {
    REQUIRE_FFMPEG();
    auto r = VideoReader::open(fixture("video-only.mp4"));
    ASSERT_TRUE(r.ok());
    VideoReader a = std::move(r).value();
    VideoReader b = std::move(a);
    EXPECT_EQ(b.width(), 64);
    auto f = b.frameAt(5);
    ASSERT_TRUE(f.ok());
    EXPECT_EQ(f->index, 5);
    auto moved = a.readNext();  // NOLINT(bugprone-use-after-move): documented behaviour
    ASSERT_FALSE(moved.ok());
    EXPECT_EQ(moved.error().code, ErrorCode::InvalidArgument);
    static_assert(!std::is_copy_constructible_v<VideoReader>);
}

}  // namespace
}  // namespace ls
