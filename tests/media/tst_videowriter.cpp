// VideoWriter round trips (decoded back with VideoReader / probeMedia / decodeAudio) and the
// side-by-side composition geometry.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/audio/audiobuffer.h"
#include "core/media/audiodecoder.h"
#include "core/media/imageops.h"
#include "core/media/mediainfo.h"
#include "core/media/videoreader.h"
#include "core/media/videowriter.h"
#include "tests/testutil.h"

namespace ls {
namespace {

namespace fs = std::filesystem;

// Frame i: a horizontal gradient whose brightness steps with i, so frames are distinct and
// their order can be checked after lossy coding.
RgbaImage testFrame(int width, int height, int i) {
    RgbaImage image;
    image.width = width;
    image.height = height;
    image.pixels.resize(size_t(width) * size_t(height) * 4);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            uint8_t* p = image.pixels.data() + (size_t(y) * width + x) * 4;
            p[0] = uint8_t((i * 5) % 200 + 20);
            p[1] = uint8_t(x * 255 / std::max(1, width - 1));
            p[2] = uint8_t(y * 255 / std::max(1, height - 1));
            p[3] = 255;
        }
    }
    return image;
}

double meanChannel(const VideoFrame& frame, int channel) {
    double sum = 0;
    const size_t n = size_t(frame.width) * frame.height;
    for (size_t i = 0; i < n; ++i)
        sum += frame.rgb[3 * i + channel];
    return sum / double(n);
}

std::string writeTone(const std::string& path, double seconds, int rate = 16000) {
    AudioBuffer audio;
    audio.sampleRate = rate;
    audio.samples.resize(size_t(seconds * rate));
    for (size_t i = 0; i < audio.samples.size(); ++i)
        audio.samples[i] = 0.5f * float(std::sin(2 * M_PI * 440.0 * double(i) / rate));
    EXPECT_TRUE(writeWav(path, audio).ok());
    return path;
}

Status writeVideo(const std::string& path, const VideoWriterSettings& settings, int frames) {
    LS_ASSIGN_OR_RETURN(VideoWriter writer, VideoWriter::open(path, settings));
    for (int i = 0; i < frames; ++i)
        LS_TRY(writer.write(testFrame(settings.width, settings.height, i)));
    return writer.finish();
}

// The container stores the exact audio duration (ffprobe shows it), but FFmpeg 5.1's decoder
// does not drop the padding of the last AAC frame (1024 samples at `aacRate`) on decode.
void expectAudioDuration(const AudioBuffer& audio, double seconds, int aacRate) {
    EXPECT_GE(audio.durationSeconds(), seconds - 0.005);
    EXPECT_LE(audio.durationSeconds(), seconds + 1024.0 / aacRate + 0.005);
}

// No "<name>.partial-*" files left in a folder.
bool noPartials(const std::string& dir) {
    for (const auto& entry : fs::directory_iterator(dir)) {
        if (entry.path().filename().string().find(".partial-") != std::string::npos)
            return false;
    }
    return true;
}

TEST(VideoWriter, RoundTripsFrameCountSizeDurationAndContent) {
    const std::string dir = test::scratchDir("videowriter-roundtrip");
    const std::string path = dir + "/out.mp4";
    VideoWriterSettings settings;
    settings.width = 96;
    settings.height = 64;
    settings.fps = 30;
    ASSERT_TRUE(writeVideo(path, settings, 45).ok());
    EXPECT_TRUE(noPartials(dir));

    auto info = probeMedia(path);
    ASSERT_TRUE(info.ok()) << info.error().message;
    EXPECT_TRUE(info->hasVideo);
    EXPECT_FALSE(info->hasAudio);
    EXPECT_EQ(info->videoCodec, "h264");
    EXPECT_EQ(info->width, 96);
    EXPECT_EQ(info->height, 64);
    EXPECT_NEAR(info->videoFps, 30.0, 1e-6);
    EXPECT_EQ(info->videoFrameCount, 45);
    EXPECT_NEAR(info->durationSeconds, 1.5, 0.001);

    auto reader = VideoReader::open(path);
    ASSERT_TRUE(reader.ok()) << reader.error().message;
    EXPECT_EQ(reader->frameCount(), 45);
    EXPECT_NEAR(reader->durationSeconds(), 1.5, 0.001);
    for (int i = 0; i < 45; ++i) {
        auto frame = reader->readNext();
        ASSERT_TRUE(frame.ok()) << "frame " << i << ": " << frame.error().message;
        EXPECT_EQ(frame->index, i);
        EXPECT_NEAR(frame->timestampSeconds, i / 30.0, 1e-6);
        EXPECT_NEAR(meanChannel(*frame, 0), double((i * 5) % 200 + 20), 3.0) << "frame " << i;
        EXPECT_NEAR(meanChannel(*frame, 1), 127.5, 4.0);
        EXPECT_NEAR(meanChannel(*frame, 2), 127.5, 4.0);
    }
    EXPECT_EQ(reader->readNext().error().code, ErrorCode::NotFound);
    // Seeking into the file lands on the right frame.
    auto frame30 = reader->frameAt(30);
    ASSERT_TRUE(frame30.ok());
    EXPECT_NEAR(meanChannel(*frame30, 0), double((30 * 5) % 200 + 20), 3.0);
}

TEST(VideoWriter, OddSizeIsPaddedToEvenAndNtscRateIsExact) {
    const std::string dir = test::scratchDir("videowriter-odd");
    const std::string path = dir + "/odd.mp4";
    VideoWriterSettings settings;
    settings.width = 63;
    settings.height = 47;
    settings.fps = 30000.0 / 1001.0;
    {
        auto writer = VideoWriter::open(path, settings);
        ASSERT_TRUE(writer.ok()) << writer.error().message;
        EXPECT_EQ(writer->encodedWidth(), 64);
        EXPECT_EQ(writer->encodedHeight(), 48);
        for (int i = 0; i < 20; ++i)
            ASSERT_TRUE(writer->write(testFrame(63, 47, i)).ok());
        ASSERT_TRUE(writer->finish().ok());
        EXPECT_TRUE(writer->finish().ok());  // a no-op
    }
    auto info = probeMedia(path);
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info->width, 64);
    EXPECT_EQ(info->height, 48);
    EXPECT_EQ(info->videoFrameCount, 20);
    EXPECT_NEAR(info->videoFps, 30000.0 / 1001.0, 1e-6);
    EXPECT_NEAR(info->durationSeconds, 20 * 1001.0 / 30000.0, 0.001);
}

TEST(VideoWriter, MuxesAudioTrimmedToTheVideo) {
    const std::string dir = test::scratchDir("videowriter-audio-trim");
    const std::string wav = writeTone(dir + "/tone.wav", 3.0);
    VideoWriterSettings settings;
    settings.width = 64;
    settings.height = 64;
    settings.audioPath = wav;
    const std::string path = dir + "/av.mp4";
    ASSERT_TRUE(writeVideo(path, settings, 45).ok());  // 1.5 s of video, 3 s of audio

    auto info = probeMedia(path);
    ASSERT_TRUE(info.ok());
    EXPECT_TRUE(info->hasAudio);
    EXPECT_EQ(info->audioCodec, "aac");
    EXPECT_EQ(info->audioSampleRate, 16000);
    EXPECT_EQ(info->audioChannels, 1);
    EXPECT_EQ(info->videoFrameCount, 45);
    EXPECT_NEAR(info->durationSeconds, 1.5, 0.03);

    auto audio = decodeAudio(path);
    ASSERT_TRUE(audio.ok()) << audio.error().message;
    expectAudioDuration(*audio, 1.5, 16000);
    // The tone is there (RMS of a 0.5 sine is 0.354).
    double sum = 0;
    for (size_t i = 4000; i < 20000; ++i)
        sum += double(audio->samples[i]) * audio->samples[i];
    EXPECT_NEAR(std::sqrt(sum / 16000.0), 0.354, 0.05);
}

TEST(VideoWriter, PadsShortAudioWithSilenceAndResamplesOddRates) {
    const std::string dir = test::scratchDir("videowriter-audio-pad");
    // 22050 Hz is an AAC rate; 11000 Hz is not and becomes 48 kHz.
    for (const int rate : {22050, 11000}) {
        const std::string wav = writeTone(dir + "/tone" + std::to_string(rate) + ".wav", 1.0, rate);
        VideoWriterSettings settings;
        settings.width = 64;
        settings.height = 48;
        settings.fps = 25;
        settings.audioPath = wav;
        const std::string path = dir + "/pad" + std::to_string(rate) + ".mp4";
        ASSERT_TRUE(writeVideo(path, settings, 75).ok());  // 3 s of video, 1 s of audio
        auto info = probeMedia(path);
        ASSERT_TRUE(info.ok());
        EXPECT_TRUE(info->hasAudio);
        EXPECT_EQ(info->audioSampleRate, rate == 22050 ? 22050 : 48000);
        EXPECT_EQ(info->videoFrameCount, 75);
        auto audio = decodeAudio(path);
        ASSERT_TRUE(audio.ok()) << audio.error().message;
        expectAudioDuration(*audio, 3.0, info->audioSampleRate);
        double loud = 0, quiet = 0;
        for (int i = 2000; i < 14000; ++i)
            loud = std::max(loud, double(std::abs(audio->samples[size_t(i)])));
        for (int i = 20000; i < 46000; ++i)
            quiet = std::max(quiet, double(std::abs(audio->samples[size_t(i)])));
        EXPECT_GT(loud, 0.4);
        EXPECT_LT(quiet, 0.01);
    }
}

TEST(VideoWriter, AudioFromAVideoFileWithStereoAudio) {
    if (std::system("ffmpeg -version >/dev/null 2>&1") != 0)
        GTEST_SKIP() << "ffmpeg CLI not found";
    const std::string dir = test::scratchDir("videowriter-audio-video");
    const std::string source = dir + "/speaker.mp4";
    const std::string cmd =
        "ffmpeg -nostdin -v error -y -f lavfi -i testsrc=size=64x48:rate=30 "
        "-f lavfi -i sine=frequency=440:sample_rate=44100 -t 2 -c:v libx264 "
        "-pix_fmt yuv420p -c:a aac -ac 2 '" +
        source + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    VideoWriterSettings settings;
    settings.width = 64;
    settings.height = 64;
    settings.audioPath = source;
    const std::string path = dir + "/out.mp4";
    ASSERT_TRUE(writeVideo(path, settings, 30).ok());
    auto info = probeMedia(path);
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info->audioChannels, 2);
    EXPECT_EQ(info->audioSampleRate, 44100);
    auto audio = decodeAudio(path);
    ASSERT_TRUE(audio.ok());
    expectAudioDuration(*audio, 1.0, 44100);
}

TEST(VideoWriter, UnfinishedWriterLeavesNoFile) {
    const std::string dir = test::scratchDir("videowriter-cancel");
    const std::string path = dir + "/cancelled.mp4";
    {
        VideoWriterSettings settings;
        settings.width = 64;
        settings.height = 64;
        auto writer = VideoWriter::open(path, settings);
        ASSERT_TRUE(writer.ok());
        for (int i = 0; i < 10; ++i)
            ASSERT_TRUE(writer->write(testFrame(64, 64, i)).ok());
        // Moving keeps the one partial file.
        VideoWriter moved = std::move(*writer);
        EXPECT_EQ(writer->write(testFrame(64, 64, 0)).error().code, ErrorCode::InvalidArgument);
        EXPECT_EQ(moved.framesWritten(), 10);
    }
    EXPECT_FALSE(fs::exists(path));
    EXPECT_TRUE(noPartials(dir));
    // An existing file at the path survives a cancelled overwrite.
    writeTone(path, 0.1);
    const auto size = fs::file_size(path);
    {
        auto writer = VideoWriter::open(path, VideoWriterSettings{});
        ASSERT_TRUE(writer.ok());
        ASSERT_TRUE(writer->write(testFrame(512, 512, 0)).ok());
    }
    EXPECT_EQ(fs::file_size(path), size);
    EXPECT_TRUE(noPartials(dir));
}

TEST(VideoWriter, ErrorsNameTheFile) {
    const std::string dir = test::scratchDir("videowriter-errors");
    VideoWriterSettings settings;
    settings.width = 64;
    settings.height = 64;

    auto missingFolder = VideoWriter::open(dir + "/nope/out.mp4", settings);
    ASSERT_FALSE(missingFolder.ok());
    EXPECT_EQ(missingFolder.error().code, ErrorCode::Io);
    EXPECT_NE(missingFolder.error().message.find("nope/out.mp4"), std::string::npos);

    VideoWriterSettings bad = settings;
    bad.width = 0;
    EXPECT_EQ(VideoWriter::open(dir + "/a.mp4", bad).error().code, ErrorCode::InvalidArgument);
    bad = settings;
    bad.fps = 0;
    EXPECT_EQ(VideoWriter::open(dir + "/a.mp4", bad).error().code, ErrorCode::InvalidArgument);
    bad = settings;
    bad.preset = "warp";
    EXPECT_EQ(VideoWriter::open(dir + "/a.mp4", bad).error().code, ErrorCode::InvalidArgument);

    auto wav = VideoWriter::open(dir + "/a.wav", settings);
    ASSERT_FALSE(wav.ok());
    EXPECT_EQ(wav.error().code, ErrorCode::Unsupported);

    // Audio from a file without audio, and from a missing file: named.
    const std::string silent = dir + "/silent.mp4";
    ASSERT_TRUE(writeVideo(silent, settings, 3).ok());
    VideoWriterSettings withAudio = settings;
    withAudio.audioPath = silent;
    auto noAudio = VideoWriter::open(dir + "/b.mp4", withAudio);
    ASSERT_FALSE(noAudio.ok());
    EXPECT_EQ(noAudio.error().code, ErrorCode::NotFound);
    EXPECT_NE(noAudio.error().message.find("silent.mp4"), std::string::npos);
    withAudio.audioPath = dir + "/missing.wav";
    auto missingAudio = VideoWriter::open(dir + "/b.mp4", withAudio);
    ASSERT_FALSE(missingAudio.ok());
    EXPECT_EQ(missingAudio.error().code, ErrorCode::Io);
    EXPECT_NE(missingAudio.error().message.find("missing.wav"), std::string::npos);

    auto writer = VideoWriter::open(dir + "/c.mp4", settings);
    ASSERT_TRUE(writer.ok());
    auto wrongSize = writer->write(testFrame(32, 64, 0));
    ASSERT_FALSE(wrongSize.ok());
    EXPECT_EQ(wrongSize.error().code, ErrorCode::InvalidArgument);
    EXPECT_NE(wrongSize.error().message.find("c.mp4"), std::string::npos);
    EXPECT_EQ(writer->finish().error().code, ErrorCode::InvalidArgument);  // no frames
    EXPECT_FALSE(fs::exists(dir + "/c.mp4"));
}

// ------------------------------------------------------------------------ composition

TEST(SideBySide, LayoutGeometry) {
    // 4:3 speaker next to a 512x512 render: a 684-wide panel (683 rounded up to even).
    SideBySideLayout l = sideBySideLayout(640, 480, 512, 512);
    EXPECT_EQ(l.height, 512);
    EXPECT_EQ(l.speakerPanel, (PixelRect{0, 0, 684, 512}));
    EXPECT_EQ(l.listener, (PixelRect{684, 0, 512, 512}));
    EXPECT_EQ(l.width, 684 + 512);
    EXPECT_EQ(l.speakerContent.height, 512);
    EXPECT_EQ(l.speakerContent.y, 0);
    EXPECT_NEAR(l.speakerContent.width, 683, 1);
    // Portrait speaker: a narrow panel filled top to bottom.
    l = sideBySideLayout(480, 640, 512, 512);
    EXPECT_EQ(l.speakerPanel, (PixelRect{0, 0, 384, 512}));
    EXPECT_EQ(l.speakerContent, (PixelRect{0, 0, 384, 512}));
    // A very wide speaker is clamped to 4 x height and letterboxed top and bottom.
    l = sideBySideLayout(4000, 500, 256, 256);
    EXPECT_EQ(l.speakerPanel.width, 1024);
    EXPECT_EQ(l.speakerContent, (PixelRect{0, 64, 1024, 128}));
    // letterboxRect centres.
    EXPECT_EQ(letterboxRect(100, 100, 300, 200), (PixelRect{50, 0, 200, 200}));
    EXPECT_EQ(letterboxRect(0, 100, 300, 200), PixelRect{});
}

TEST(SideBySide, ComposesSpeakerLetterboxedAndListenerUnchanged) {
    VideoFrame speaker;
    speaker.width = 200;
    speaker.height = 100;  // 2:1 into a square panel => bars above and below
    speaker.rgb.assign(size_t(200) * 100 * 3, 0);
    for (size_t i = 0; i < speaker.rgb.size(); i += 3)
        speaker.rgb[i] = 255;  // red
    RgbaImage listener = testFrame(128, 128, 3);
    SideBySideLayout layout = sideBySideLayout(100, 100, 128, 128);  // a 128-wide panel
    auto out = composeSideBySide(&speaker, listener, layout);
    ASSERT_TRUE(out.ok()) << out.error().message;
    EXPECT_EQ(out->width, 256);
    EXPECT_EQ(out->height, 128);
    auto px = [&](int x, int y) { return out->pixels.data() + (size_t(y) * out->width + x) * 4; };
    // Speaker content: 128x64 at y = 32.
    EXPECT_EQ(px(64, 64)[0], 255);
    EXPECT_EQ(px(64, 64)[1], 0);
    EXPECT_EQ(px(64, 64)[3], 255);
    EXPECT_EQ(px(64, 10)[0], 0);  // bar
    EXPECT_EQ(px(64, 120)[0], 0);
    EXPECT_EQ(px(64, 10)[3], 255);
    // The listener is copied exactly.
    for (int y = 0; y < 128; y += 17) {
        for (int x = 0; x < 128; x += 13) {
            const uint8_t* src = listener.pixels.data() + (size_t(y) * 128 + x) * 4;
            EXPECT_EQ(std::vector<uint8_t>(src, src + 4),
                      std::vector<uint8_t>(px(128 + x, y), px(128 + x, y) + 4));
        }
    }
    // No speaker frame: a blank panel.
    auto blank = composeSideBySide(nullptr, listener, layout, Rgba8{10, 20, 30, 255});
    ASSERT_TRUE(blank.ok());
    EXPECT_EQ(blank->pixels[0], 10);
    EXPECT_EQ(blank->pixels[2], 30);
    // A listener image of the wrong size is refused.
    EXPECT_FALSE(composeSideBySide(&speaker, testFrame(64, 64, 0), layout).ok());
    // letterbox() on an RgbaImage.
    auto boxed = letterbox(toRgba(speaker), 50, 50);
    ASSERT_TRUE(boxed.ok());
    EXPECT_EQ(boxed->pixels[(size_t(25) * 50 + 25) * 4], 255);
    EXPECT_EQ(boxed->pixels[(size_t(2) * 50 + 25) * 4], 0);
}

}  // namespace
}  // namespace ls
