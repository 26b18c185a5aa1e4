// core/plot: the report canvas (raster and SVG from the same calls) and PNG files.
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "core/plot/canvas.h"
#include "core/plot/png.h"
#include "tests/testutil.h"

namespace ls {
namespace {

// The brightest channel value inside [x0, x1) x [y0, y1).
int brightest(const RgbaImage& im, int x0, int y0, int x1, int y1) {
    int best = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            best = std::max<int>(best, im.pixels[(size_t(y) * size_t(im.width) + size_t(x)) * 4]);
    return best;
}

TEST(Canvas, DrawsAntialiasedTextInItsBox) {
    PlotCanvas c(60, 20, {0, 0, 0});
    const double w = c.text(2, 2, "8", {255, 255, 255});
    EXPECT_GT(w, 3.0);
    EXPECT_GT(PlotCanvas::textWidth("12"), PlotCanvas::textWidth("1"));
    EXPECT_GT(PlotCanvas::textWidth("TITLE", 2), PlotCanvas::textWidth("TITLE", 1));
    const RgbaImage im = c.image();
    ASSERT_EQ(im.width, 60);
    ASSERT_EQ(im.height, 20);
    EXPECT_GT(brightest(im, 2, 2, 2 + int(w), 14), 160);  // the glyph is inked
    EXPECT_EQ(brightest(im, 20, 0, 60, 20), 0);           // nothing right of it
    EXPECT_EQ(im.pixels[3], 255);                         // opaque
}

TEST(Canvas, ShapesLandWhereTheyAreDrawn) {
    PlotCanvas c(40, 40, {10, 10, 10});
    c.fillRect(5, 5, 10, 10, {200, 0, 0});
    c.dot(30, 30, 4, {0, 200, 0});
    c.line(0, 20, 39, 20, {0, 0, 200});
    const RgbaImage im = c.image();
    auto at = [&](int x, int y, int ch) {
        return im.pixels[(size_t(y) * 40 + size_t(x)) * 4 + ch];
    };
    EXPECT_EQ(at(10, 10, 0), 200);
    EXPECT_EQ(at(30, 30, 1), 200);
    EXPECT_EQ(at(20, 20, 2), 200);
    EXPECT_EQ(at(2, 2, 0), 10);
}

TEST(Canvas, SvgFromTheSameCalls) {
    PlotCanvas c(50, 30, {255, 255, 255}, PlotCanvas::Kind::Svg);
    c.line(0, 0, 49, 29, {0, 0, 0}, 2);
    c.text(2, 2, "LAG", {0, 0, 0});
    const std::string svg = c.svg();
    EXPECT_NE(svg.find("<svg"), std::string::npos);
    EXPECT_NE(svg.find("width=\"50px\""), std::string::npos);  // pixels, as the raster
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
    EXPECT_EQ(c.svg(), svg);  // finished once
    EXPECT_EQ(PlotCanvas(5, 5, {0, 0, 0}).svg(), "");
}

TEST(Canvas, TextThatIsNotUtf8DoesNotStopTheDrawing) {
    PlotCanvas c(40, 20, {0, 0, 0});
    c.text(2, 2, std::string("bad \xff\xfe utf-8"), {255, 255, 255});
    c.fillRect(30, 10, 5, 5, {0, 200, 0});
    const RgbaImage im = c.image();
    EXPECT_EQ(im.pixels[(12 * 40 + 32) * 4 + 1], 200);
    EXPECT_GT(PlotCanvas::textWidth("\xff"), 0.0);
}

TEST(Canvas, BlitsAnImage) {
    RgbaImage tile;
    tile.width = tile.height = 4;
    tile.pixels.assign(64, 0);
    for (size_t i = 0; i < 16; ++i) {
        tile.pixels[i * 4 + 1] = 180;
        tile.pixels[i * 4 + 3] = 255;
    }
    PlotCanvas c(10, 10, {0, 0, 0});
    c.blit(tile, 3, 3);
    const RgbaImage im = c.image();
    EXPECT_EQ(im.pixels[(4 * 10 + 4) * 4 + 1], 180);
    EXPECT_EQ(im.pixels[(8 * 10 + 8) * 4 + 1], 0);
}

TEST(Png, RoundTripAndNamedErrors) {
    const std::string dir = test::scratchDir("png");
    RgbaImage img;
    img.width = 3;
    img.height = 2;
    img.pixels = {255, 0,  0,  255, 0,  255, 0,  255, 0,  0,   255, 255,
                  10,  20, 30, 40,  50, 60,  70, 80,  90, 100, 110, 120};
    ASSERT_TRUE(writePng(dir + "/a.png", img).ok());
    auto back = readPng(dir + "/a.png");
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->width, 3);
    EXPECT_EQ(back->height, 2);
    EXPECT_EQ(back->pixels, img.pixels);

    auto missing = readPng(dir + "/missing.png");
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().code, ErrorCode::Io);
    EXPECT_NE(missing.error().message.find("missing.png"), std::string::npos);
    {
        std::FILE* f = std::fopen((dir + "/text.png").c_str(), "wb");
        std::fputs("not a png", f);
        std::fclose(f);
    }
    auto text = readPng(dir + "/text.png");
    ASSERT_FALSE(text.ok());
    EXPECT_EQ(text.error().code, ErrorCode::Format);
    RgbaImage empty;
    EXPECT_FALSE(writePng(dir + "/empty.png", empty).ok());
    EXPECT_FALSE(writePng(dir + "/no/such/dir/x.png", img).ok());
}

}  // namespace
}  // namespace ls
