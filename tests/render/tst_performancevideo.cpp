#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "core/face/proxyhead.h"
#include "core/media/mediainfo.h"
#include "core/render/performancevideo.h"
#include "tests/testutil.h"

namespace ls {
namespace {

MotionSequence nodding(int frames) {
    MotionSequence m(frames, 30.0);
    for (int t = 0; t < frames; ++t) {
        m.data()(t, kRotationOffset) = float(0.2 * std::sin(0.3 * t));
        m.data()(t, 1) = float(0.5 + 0.5 * std::sin(0.1 * t));
    }
    return m;
}

TEST(PerformanceVideo, RendersEveryFrameAndDecodesBack) {
    const ProxyHead head;
    const std::string out = test::scratchDir("perfvideo") + "/listener.mp4";
    PerformanceVideoSettings s;
    s.width = 96;
    s.height = 96;
    int64_t last = 0;
    CallbackProgress progress([&](int64_t done, int64_t, std::string_view) { last = done; });
    auto summary = renderPerformanceVideo(head, nodding(24), s, out, progress);
    ASSERT_TRUE(summary.ok()) << summary.error().message;
    EXPECT_EQ(summary->frames, 24);
    EXPECT_EQ(last, 24);
    EXPECT_FALSE(summary->hasAudio);
    auto info = probeMedia(out);
    ASSERT_TRUE(info.ok()) << info.error().message;
    EXPECT_TRUE(info->hasVideo);
    EXPECT_EQ(info->width, 96);
    EXPECT_EQ(info->videoFrameCount, 24);
}

TEST(PerformanceVideo, CancelLeavesNoFileAndBadInputIsNamed) {
    const ProxyHead head;
    const std::string dir = test::scratchDir("perfvideo_cancel");
    PerformanceVideoSettings s;
    s.width = 64;
    s.height = 64;
    test::CancelAfter cancel(5);
    auto cancelled = renderPerformanceVideo(head, nodding(40), s, dir + "/c.mp4", cancel);
    ASSERT_FALSE(cancelled.ok());
    EXPECT_EQ(cancelled.error().code, ErrorCode::Cancelled);
    EXPECT_TRUE(std::filesystem::is_empty(dir));

    MotionSequence bad = nodding(10);
    bad.data()(3, 2) = std::numeric_limits<float>::quiet_NaN();
    auto nan = renderPerformanceVideo(head, bad, s, dir + "/n.mp4", nullProgress());
    ASSERT_FALSE(nan.ok());
    EXPECT_NE(nan.error().message.find("n.mp4"), std::string::npos);

    s.speakerVideo = dir + "/missing.mp4";
    auto missing = renderPerformanceVideo(head, nodding(10), s, dir + "/m.mp4", nullProgress());
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("missing.mp4"), std::string::npos);
    EXPECT_TRUE(std::filesystem::is_empty(dir));
}

}  // namespace
}  // namespace ls
