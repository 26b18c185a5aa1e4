// The proxy head rendered from a known speaker motion and tracked back: the detector must see
// the head, and the recovered head pitch, yaw and jaw opening must follow the known motion.
// Rendered in-process exactly as `listener-cli render` does (FaceRenderer -> VideoWriter, H.264),
// so the test does not depend on the CLI (and libtorch) being built. Needs an X display (the
// renderer uses GLX; ctest runs it under Xvfb with the render tests) and the shape predictor
// (libdlib-data).

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "core/face/proxyhead.h"
#include "core/media/videowriter.h"
#include "core/render/facerenderer.h"
#include "core/track/speakertracker.h"
#include "tests/testutil.h"

namespace ls {
namespace {

constexpr double kPi = 3.14159265358979323846;

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
    const size_t n = a.size();
    double ma = 0, mb = 0;
    for (size_t i = 0; i < n; ++i) {
        ma += a[i] / n;
        mb += b[i] / n;
    }
    double sab = 0, saa = 0, sbb = 0;
    for (size_t i = 0; i < n; ++i) {
        sab += (a[i] - ma) * (b[i] - mb);
        saa += (a[i] - ma) * (a[i] - ma);
        sbb += (b[i] - mb) * (b[i] - mb);
    }
    return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

// Eight seconds of a speaker: nods (two rhythms), a slow turn, a little roll, the jaw opening
// and closing with the syllables, a slow smile and two blinks.
MotionSequence knownMotion() {
    const int frames = 240;
    MotionSequence m(frames, 30.0);
    for (int t = 0; t < frames; ++t) {
        const double s = t / 30.0;
        EulerAngles e;
        e.pitch = 0.15 * std::sin(2 * kPi * 0.4 * s) + 0.05 * std::sin(2 * kPi * 1.3 * s);
        e.yaw = 0.25 * std::sin(2 * kPi * 0.23 * s + 1.0);
        e.roll = 0.05 * std::sin(2 * kPi * 0.31 * s);
        const Eigen::Vector3f aa = eulerToAxisAngle(e);
        for (int i = 0; i < 3; ++i)
            m.data()(t, kRotationOffset + i) = aa(i);
        m.data()(t, kJawOffset) = float(0.12 + 0.1 * std::sin(2 * kPi * 1.1 * s));
        m.data()(t, 1) = float(0.5 + 0.5 * std::sin(2 * kPi * 0.17 * s));
        const double blink =
            std::exp(-std::pow((s - 2.5) / 0.08, 2)) + std::exp(-std::pow((s - 6.0) / 0.08, 2));
        m.data()(t, 3) = float(1.5 * blink);
    }
    return m;
}

TEST(ProxyRoundTrip, TracksTheRenderedProxyHeadBack) {
    if (!std::getenv("DISPLAY"))
        GTEST_SKIP() << "no X display: listener-cli render needs one (run under xvfb-run)";
    if (!std::filesystem::exists(LandmarkDetector::defaultPredictorPath()))
        GTEST_SKIP() << LandmarkDetector::defaultPredictorPath()
                     << " not found (Debian package libdlib-data)";
    const std::string dir = test::scratchDir("track-proxy-roundtrip");
    const MotionSequence known = knownMotion();
    const std::string video = dir + "/proxy.mp4";
    ProxyHead head;
    {
        RenderSettings rs;
        rs.width = 640;
        rs.height = 360;
        auto renderer = FaceRenderer::create(head, rs);
        if (!renderer.ok() && renderer.error().code == ErrorCode::Unsupported)
            GTEST_SKIP() << renderer.error().message;
        ASSERT_TRUE(renderer.ok()) << renderer.error().message;
        VideoWriterSettings ws;
        ws.width = rs.width;
        ws.height = rs.height;
        ws.fps = known.fps();
        auto writer = VideoWriter::open(video, ws);
        ASSERT_TRUE(writer.ok()) << writer.error().message;
        for (int t = 0; t < known.frames(); ++t) {
            auto image = (*renderer)->renderFrame(known.data().row(t).data());
            ASSERT_TRUE(image.ok()) << image.error().message;
            ASSERT_TRUE(writer->write(*image).ok());
        }
        ASSERT_TRUE(writer->finish().ok());
    }

    auto tracker = SpeakerTracker::create(head, TrackerSettings{});
    ASSERT_TRUE(tracker.ok()) << tracker.error().message;
    auto track = (*tracker)->trackVideo(video);
    ASSERT_TRUE(track.ok()) << track.error().message;
    ASSERT_EQ(track->motion.frames(), known.frames());

    int detected = 0;
    for (const TrackedFrame& f : track->frames)
        detected += f.detected;
    const double detectionRate = double(detected) / known.frames();
    std::vector<double> kp, ky, kj, tp, ty, tj;
    for (int t = 0; t < known.frames(); ++t) {
        const EulerAngles a = known.headEuler(t), b = track->motion.headEuler(t);
        kp.push_back(a.pitch);
        ky.push_back(a.yaw);
        kj.push_back(known.jaw(t).x());
        tp.push_back(b.pitch);
        ty.push_back(b.yaw);
        tj.push_back(track->motion.jaw(t).x());
    }
    const double pPitch = pearson(kp, tp), pYaw = pearson(ky, ty), pJaw = pearson(kj, tj);
    std::printf(
        "proxy round trip: %d frames 640x360, detector found the head in %.1f%% of "
        "frames, coverage %.1f%%, %.1f frames/s\n",
        known.frames(), 100 * detectionRate, 100 * track->coverage, track->framesPerSecond);
    std::printf("  PCC known vs tracked: pitch %.3f, yaw %.3f, jaw %.3f\n", pPitch, pYaw, pJaw);
    // Where the detector misses the head: the known pose of those frames.
    for (int t = 0; t < known.frames(); ++t)
        if (!track->frames[size_t(t)].detected) {
            const EulerAngles a = known.headEuler(t);
            std::printf("  missed frame %d: pitch %.2f yaw %.2f roll %.2f jaw %.2f\n", t, a.pitch,
                        a.yaw, a.roll, known.jaw(t).x());
        }
    EXPECT_GE(detectionRate, 0.9);
    EXPECT_GE(pPitch, 0.8);
    EXPECT_GE(pYaw, 0.8);
    EXPECT_GE(pJaw, 0.8);
}

}  // namespace
}  // namespace ls
