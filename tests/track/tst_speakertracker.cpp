// Speaker tracking on real pixels: the astronaut photo (public domain, Debian's python3-skimage)
// warped by known rotations, perspective turns, scales and shifts into H.264 videos made at test
// time (tests/track/warpedvideo.cpp), tracked back with dlib and the proxy head.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "core/face/proxyhead.h"
#include "core/track/speakertracker.h"
#include "tests/testutil.h"
#include "tests/track/warpedvideo.h"

namespace ls {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr int kWidth = 640, kHeight = 360;
constexpr double kWarpFocal = 900.0;  // the virtual camera of the perspective turn

bool haveShapePredictor() {
    return std::filesystem::exists(LandmarkDetector::defaultPredictorPath());
}

#define REQUIRE_FIXTURES()                                                              \
    do {                                                                                \
        if (test::astronautPhotoPath().empty())                                         \
            GTEST_SKIP() << "astronaut.png not found (Debian package python3-skimage)"; \
        if (!haveShapePredictor())                                                      \
            GTEST_SKIP() << LandmarkDetector::defaultPredictorPath()                    \
                         << " not found (Debian package libdlib-data)";                 \
    } while (0)

// One tracker for the whole test program (loading the predictor takes about a second).
struct Shared {
    ProxyHead head;
    std::unique_ptr<SpeakerTracker> tracker;
    VideoFrame photo;
    Eigen::Vector2d faceCentre;
    double photoIod = 0;
};

Shared& shared() {
    static Shared* s = [] {
        auto* sh = new Shared();
        auto t = SpeakerTracker::create(sh->head, TrackerSettings{});
        if (!t.ok()) {
            ADD_FAILURE() << t.error().message;
            return sh;
        }
        sh->tracker = std::move(t).value();
        auto photo = readImageFile(test::astronautPhotoPath());
        if (!photo.ok()) {
            ADD_FAILURE() << photo.error().message;
            return sh;
        }
        sh->photo = std::move(photo).value();
        // Where the face is in the photo: detect it once, untransformed.
        auto det = LandmarkDetector::create(LandmarkDetector::defaultPredictorPath());
        GrayImage g;
        toGray(sh->photo, g);
        const auto boxes = (*det)->detect(g);
        if (boxes.empty()) {
            ADD_FAILURE() << "no face found in the astronaut photo";
            return sh;
        }
        const Landmarks2D lm = (*det)->landmarks(g, boxes[0]);
        sh->faceCentre = lm.colwise().mean().transpose();
        sh->photoIod =
            (lm.block<6, 2>(42, 0).colwise().mean() - lm.block<6, 2>(36, 0).colwise().mean())
                .norm();
        return sh;
    }();
    return *s;
}

// Frames 0-29 hold the photo still (camera noise only); then it rolls, turns, scales and moves.
constexpr int kStill = 30;

test::Warp warpAt(int t) {
    test::Warp w;
    w.scale = 1.6;
    if (t < kStill)
        return w;
    t -= kStill;
    const double pi2 = 2.0 * 3.14159265358979323846;
    w.roll = 20.0 * kDeg * std::sin(pi2 * t / 75.0);
    w.yaw = 6.0 * kDeg * std::sin(pi2 * t / 50.0);
    w.scale = 1.6 + 0.3 * std::sin(pi2 * t / 90.0);
    w.dx = 80.0 * std::sin(pi2 * t / 110.0);
    w.dy = 25.0 * std::sin(pi2 * t / 65.0);
    return w;
}

// Camera noise: every pixel and channel gets an independent N(0, 2.5^2) offset.
void addNoise(VideoFrame& f, uint32_t seed) {
    std::mt19937 gen(seed);
    std::normal_distribution<double> n(0.0, 2.5);
    for (uint8_t& v : f.rgb)
        v = uint8_t(std::clamp(std::lround(v + n(gen)), 0L, 255L));
}

std::string makeWarpedVideo(const std::string& name, int frames, bool cutAway) {
    const std::string path = test::scratchDir("track-" + name) + "/" + name + ".mp4";
    Shared& s = shared();
    std::vector<VideoFrame> out;
    for (int t = 0; t < frames; ++t) {
        if (cutAway && t >= 30 && t < 50) {
            // A cut-away: a scene without a face (a smooth colour ramp with some texture).
            VideoFrame f;
            f.width = kWidth;
            f.height = kHeight;
            f.rgb.resize(size_t(kWidth) * kHeight * 3);
            for (int y = 0; y < kHeight; ++y)
                for (int x = 0; x < kWidth; ++x)
                    for (int c = 0; c < 3; ++c)
                        f.rgb[(size_t(y) * kWidth + size_t(x)) * 3 + size_t(c)] = uint8_t(
                            (x / 3 + y * (c + 1) / 4 + ((x / 16 + y / 16) % 2) * 40) & 0xFF);
            out.push_back(std::move(f));
            continue;
        }
        const Eigen::Matrix3d h =
            test::warpHomography(warpAt(t), s.faceCentre, kWidth, kHeight, kWarpFocal);
        out.push_back(test::warpImage(s.photo, h, kWidth, kHeight));
        addNoise(out.back(), uint32_t(t + 1));
    }
    const Status st = test::writeVideo(path, out, 30.0);
    EXPECT_TRUE(st.ok()) << (st.ok() ? "" : st.error().message);
    return path;
}

// Euler angles of the rotation that takes the head from frame 0 to frame t (model frame).
EulerAngles relativeEuler(const SpeakerTrack& track, int t) {
    const Eigen::Matrix3d rel =
        track.frames[size_t(t)].fit.rotation * track.frames[0].fit.rotation.transpose();
    return axisAngleToEuler(axisAngleFromRotation(rel).cast<float>());
}

TEST(SpeakerTracker, RecoversRollOfAWarpedPhoto) {
    REQUIRE_FIXTURES();
    Shared& s = shared();
    ASSERT_TRUE(s.tracker);
    const int frames = 180;
    const std::string video = makeWarpedVideo("astronaut", frames, false);
    const std::clock_t cpu0 = std::clock();
    auto track = s.tracker->trackVideo(video);
    const double cpuSeconds = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
    ASSERT_TRUE(track.ok()) << track.error().message;
    ASSERT_EQ(int(track->frames.size()), frames);
    std::printf("  CPU time of tracking (both threads): %.2f ms per frame\n",
                1000 * cpuSeconds / frames);
    EXPECT_GE(track->coverage, 0.98);
    ASSERT_TRUE(track->frames[0].valid);

    // A rotation of the picture by +roll (clockwise on screen) is a head roll of -roll in the
    // model frame (x to the subject's left, y up, z towards the camera).
    double maxRoll = 0, sumRoll2 = 0, sumYawErr2 = 0;
    int n = 0;
    std::vector<Eigen::Matrix<double, 68, 2>> backRaw, backSmooth;
    for (int t = 0; t < frames; ++t) {
        const TrackedFrame& f = track->frames[size_t(t)];
        if (!f.valid)
            continue;
        const test::Warp w = warpAt(t);
        const EulerAngles e = relativeEuler(*track, t);
        const double err = std::fabs(e.roll - (-w.roll));
        maxRoll = std::max(maxRoll, err);
        sumRoll2 += err * err;
        sumYawErr2 += std::pow(e.yaw - (-w.yaw), 2);
        ++n;
        // Landmarks mapped back into the photo: a perfect tracker gives the same points.
        const Eigen::Matrix3d inv =
            test::warpHomography(w, s.faceCentre, kWidth, kHeight, kWarpFocal).inverse();
        Eigen::Matrix<double, 68, 2> r, m;
        for (int i = 0; i < 68; ++i) {
            r.row(i) = test::applyHomography(inv, f.raw.row(i).transpose()).transpose();
            m.row(i) = test::applyHomography(inv, f.smoothed.row(i).transpose()).transpose();
        }
        backRaw.push_back(r);
        backSmooth.push_back(m);
    }
    // Stability: rms distance of the back-mapped points from their mean over the whole video
    // (moving); jitter: the same over the still opening (camera noise only) and the rms
    // second difference over the whole video (frame-to-frame noise, blind to slow bias). All
    // as per cent of the photo's inter-ocular distance.
    using Points = std::vector<Eigen::Matrix<double, 68, 2>>;
    auto spread = [&](const Points& pts, size_t first, size_t last) {
        Eigen::Matrix<double, 68, 2> mean = Eigen::Matrix<double, 68, 2>::Zero();
        for (size_t t = first; t < last; ++t)
            mean += pts[t] / double(last - first);
        double ss = 0;
        for (size_t t = first; t < last; ++t)
            ss += (pts[t] - mean).rowwise().squaredNorm().sum();
        return 100 * std::sqrt(ss / (68.0 * double(last - first))) / s.photoIod;
    };
    auto secondDiff = [&](const Points& pts) {
        double ss = 0;
        for (size_t t = 1; t + 1 < pts.size(); ++t)
            ss += (pts[t] - 0.5 * (pts[t - 1] + pts[t + 1])).rowwise().squaredNorm().sum();
        return 100 * std::sqrt(ss / (68.0 * double(pts.size() - 2))) / s.photoIod;
    };
    ASSERT_EQ(int(backRaw.size()), frames);  // every frame valid, so indices are frames
    const double rmsRoll = std::sqrt(sumRoll2 / n);
    std::printf(
        "astronaut: %d frames %dx%d, coverage %.3f, detection rate %.3f, %d whole-frame "
        "searches, %.1f frames/s (machine load affects this)\n",
        frames, kWidth, kHeight, track->coverage, track->detectionRate, track->fullSearches,
        track->framesPerSecond);
    std::printf(
        "  roll error (recovered vs known, +-20 deg): max %.2f deg, rms %.2f deg; yaw "
        "(planar perspective turn, +-6 deg) rms error %.2f deg\n",
        maxRoll / kDeg, rmsRoll / kDeg, std::sqrt(sumYawErr2 / n) / kDeg);
    const double stillRaw = spread(backRaw, 2, kStill - 2);
    const double stillSmooth = spread(backSmooth, 2, kStill - 2);
    std::printf(
        "  landmarks, per cent of the inter-ocular distance, raw -> smoothed: still-frame "
        "jitter %.2f -> %.2f, frame-to-frame (2nd difference) %.2f -> %.2f, spread over "
        "the moving video %.2f -> %.2f\n",
        stillRaw, stillSmooth, secondDiff(backRaw), secondDiff(backSmooth),
        spread(backRaw, 0, backRaw.size()), spread(backSmooth, 0, backSmooth.size()));
    EXPECT_LE(maxRoll, 2.0 * kDeg);
    EXPECT_LT(stillSmooth, stillRaw);
    EXPECT_LT(secondDiff(backSmooth), secondDiff(backRaw));
    EXPECT_LE(spread(backSmooth, 0, backSmooth.size()), 3.0);
}

TEST(SpeakerTracker, MarksCutAwaysMissingAndFillsThemSmoothly) {
    REQUIRE_FIXTURES();
    Shared& s = shared();
    ASSERT_TRUE(s.tracker);
    const int frames = 90;
    const std::string video = makeWarpedVideo("cutaway", frames, true);
    auto track = s.tracker->trackVideo(video);
    ASSERT_TRUE(track.ok()) << track.error().message;
    ASSERT_EQ(int(track->frames.size()), frames);
    int wrong = 0;
    for (int t = 0; t < frames; ++t) {
        const bool faceShown = t < 30 || t >= 50;
        wrong += track->frames[size_t(t)].valid != faceShown;
    }
    std::printf("cut-away: coverage %.3f (70/90 = %.3f expected), %d frames misclassified\n",
                track->coverage, 70.0 / 90.0, wrong);
    EXPECT_LE(wrong, 2);
    EXPECT_NEAR(track->coverage, 70.0 / 90.0, 2.5 / 90.0);
    // The gap holds values between the frames around it, never garbage.
    ASSERT_TRUE(track->motion.checkFinite("tracked").ok());
    const auto& m = track->motion.data();
    for (int c = 0; c < kMotionDims; ++c) {
        const float lo = std::min(m(29, c), m(50, c)) - 1e-5f;
        const float hi = std::max(m(29, c), m(50, c)) + 1e-5f;
        for (int t = 31; t < 49; ++t) {
            EXPECT_GE(m(t, c), lo) << "frame " << t << " column " << c;
            EXPECT_LE(m(t, c), hi) << "frame " << t << " column " << c;
        }
    }
    const Json summary = track->summary();
    ASSERT_EQ(summary["missing_ranges"].size(), 1u);
    EXPECT_NEAR(summary["missing_ranges"][0][0].get<double>(), 30, 2);
    EXPECT_NEAR(summary["missing_ranges"][0][1].get<double>(), 50, 2);
}

TEST(SpeakerTracker, ErrorsNameTheFile) {
    ProxyHead head;
    TrackerSettings settings;
    settings.predictorPath = "/nonexistent/predictor.dat";
    auto t = SpeakerTracker::create(head, settings);
    ASSERT_FALSE(t.ok());
    EXPECT_EQ(t.error().code, ErrorCode::NotFound);
    EXPECT_NE(t.error().message.find("/nonexistent/predictor.dat"), std::string::npos);
    EXPECT_NE(t.error().message.find("libdlib-data"), std::string::npos);
    if (!haveShapePredictor())
        GTEST_SKIP() << "shape predictor not installed (libdlib-data)";
    ASSERT_TRUE(shared().tracker);
    auto r = shared().tracker->trackVideo("/nonexistent/video.mp4");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("/nonexistent/video.mp4"), std::string::npos);
}

TEST(SpeakerTracker, CancelsOnRequest) {
    REQUIRE_FIXTURES();
    ASSERT_TRUE(shared().tracker);
    const std::string video = makeWarpedVideo("cancel", 20, false);
    // Cancelled from the progress callback after five frames, as a GUI's cancel button would.
    CallbackProgress* self = nullptr;
    int64_t last = 0;
    CallbackProgress progress([&](int64_t done, int64_t, std::string_view) {
        last = done;
        if (done >= 5)
            self->cancel();
    });
    self = &progress;
    auto r = shared().tracker->trackVideo(video, progress);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::Cancelled);
    EXPECT_LT(last, 20);
}

}  // namespace
}  // namespace ls
