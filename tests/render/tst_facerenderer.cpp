#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "core/face/proxyhead.h"
#include "core/plot/png.h"
#include "core/render/facerenderer.h"
#include "tests/render/renderposes.h"
#include "tests/testutil.h"

namespace ls {
namespace {

// Baseline tolerance (documented in docs/face.md): the mean absolute difference over all RGB
// samples at most 2.0 (of 255), and at most 1% of pixels with any channel differing by more
// than 32. This absorbs rasterisation differences between Mesa versions, not a changed head.
constexpr double kMaxMeanAbsDiff = 2.0;
constexpr double kMaxDifferingFraction = 0.01;
constexpr int kPixelThreshold = 32;
constexpr int kBaselineSize = 256;

const ProxyHead& head() {
    static const ProxyHead h;
    return h;
}

RenderSettings baselineSettings() {
    RenderSettings s;
    s.width = kBaselineSize;
    s.height = kBaselineSize;
    return s;
}

std::unique_ptr<FaceRenderer> makeRenderer(const RenderSettings& s) {
    auto r = FaceRenderer::create(head(), s);
    if (!r.ok()) {
        ADD_FAILURE() << r.error().message;
        return nullptr;
    }
    return std::move(r).value();
}

struct Diff {
    double meanAbs = 0;
    double differingFraction = 0;
};

Diff compare(const RgbaImage& a, const RgbaImage& b) {
    Diff d;
    const size_t n = size_t(a.width) * size_t(a.height);
    size_t differing = 0;
    double sum = 0;
    for (size_t i = 0; i < n; ++i) {
        int mx = 0;
        for (int c = 0; c < 3; ++c) {
            const int e =
                std::abs(int(a.pixels[i * 4 + size_t(c)]) - int(b.pixels[i * 4 + size_t(c)]));
            sum += e;
            mx = std::max(mx, e);
        }
        differing += mx > kPixelThreshold;
    }
    d.meanAbs = sum / double(3 * n);
    d.differingFraction = double(differing) / double(n);
    return d;
}

TEST(FaceRenderer, RejectsBadSettingsAndVertexCounts) {
    RenderSettings s;
    s.width = 8;
    auto r = FaceRenderer::create(head(), s);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
    s.width = 5000;
    EXPECT_FALSE(FaceRenderer::create(head(), s).ok());

    auto renderer = makeRenderer(baselineSettings());
    ASSERT_TRUE(renderer);
    auto bad = renderer->render(Vertices::Zero(10, 3));
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, ErrorCode::InvalidArgument);
}

TEST(FaceRenderer, WithoutADisplayCreateFailsCleanly) {
    const char* display = std::getenv("DISPLAY");
    const std::string saved = display ? display : "";
    unsetenv("DISPLAY");
    auto r = FaceRenderer::create(head(), baselineSettings());
    if (!saved.empty())
        setenv("DISPLAY", saved.c_str(), 1);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::Unsupported);
    EXPECT_NE(r.error().message.find("Xvfb"), std::string::npos);
}

TEST(FaceRenderer, RendersAnOpaqueFrameOfTheRequestedSize) {
    RenderSettings s;
    s.width = 160;
    s.height = 120;
    s.background = Eigen::Vector3f(0.0f, 0.0f, 1.0f);
    auto renderer = makeRenderer(s);
    ASSERT_TRUE(renderer);
    auto image = renderer->render(head().neutral());
    ASSERT_TRUE(image.ok()) << image.error().message;
    EXPECT_EQ(image->width, 160);
    EXPECT_EQ(image->height, 120);
    ASSERT_EQ(image->pixels.size(), size_t(160 * 120 * 4));
    // Corners show the background; the centre shows the (skin-coloured, not blue) face.
    const uint8_t* corner = image->pixels.data();
    EXPECT_EQ(corner[0], 0);
    EXPECT_EQ(corner[2], 255);
    EXPECT_EQ(corner[3], 255);
    const uint8_t* centre = image->pixels.data() + (size_t(60) * 160 + 80) * 4;
    EXPECT_GT(centre[0], centre[2]);
    // Rendering is repeatable, and updating the points in place changes the picture.
    auto again = renderer->render(head().neutral());
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(again->pixels, image->pixels);
    std::vector<float> f(kMotionDims, 0.0f);
    f[kRotationOffset + 1] = 0.4f;
    auto turned = renderer->renderFrame(f.data());
    ASSERT_TRUE(turned.ok());
    EXPECT_GT(compare(*turned, *image).differingFraction, 0.02);
}

TEST(FaceRenderer, MatchesTheBaselines) {
    auto renderer = makeRenderer(baselineSettings());
    ASSERT_TRUE(renderer);
    const std::string outDir = test::scratchDir("render_baselines");
    for (const test::NamedPose& pose : test::docPoses()) {
        SCOPED_TRACE(pose.name);
        auto image = renderer->renderFrame(pose.frame.data());
        ASSERT_TRUE(image.ok()) << image.error().message;
        const std::string baselinePath =
            std::string(LS_SOURCE_DIR) + "/tests/render/baselines/face-" + pose.name + ".png";
        const std::string actualPath = outDir + "/face-" + pose.name + "-actual.png";
        auto baseline = readPng(baselinePath);
        if (!baseline.ok() || baseline->width != image->width ||
            baseline->height != image->height) {
            ASSERT_TRUE(writePng(actualPath, *image).ok());
            FAIL() << "no usable baseline " << baselinePath << "; the render is at " << actualPath;
        }
        const Diff d = compare(*image, *baseline);
        if (d.meanAbs > kMaxMeanAbsDiff || d.differingFraction > kMaxDifferingFraction) {
            ASSERT_TRUE(writePng(actualPath, *image).ok());
            ADD_FAILURE() << "render differs from " << baselinePath << ": mean abs diff "
                          << d.meanAbs << " (max " << kMaxMeanAbsDiff << "), "
                          << 100 * d.differingFraction << "% pixels differ (max "
                          << 100 * kMaxDifferingFraction << "%); actual image: " << actualPath;
        }
    }
}

}  // namespace
}  // namespace ls
