#include "core/plot/canvas.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>

namespace ls {

namespace {

constexpr double kSmallText = 9.0;  // px, scale 1

cairo_status_t appendTo(void* closure, const unsigned char* data, unsigned int length) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
    return CAIRO_STATUS_SUCCESS;
}

void setColour(cairo_t* cr, PlotCanvas::Colour c) {
    cairo_set_source_rgb(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0);
}

void setFont(cairo_t* cr, int scale) {
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           scale >= 2 ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, kSmallText * (scale >= 2 ? 1.45 : 1.0) * std::max(1, scale / 2));
}

// Cairo's native-endian premultiplied ARGB32 pixels as RGBA bytes.
RgbaImage toRgba(cairo_surface_t* surface) {
    cairo_surface_flush(surface);
    RgbaImage out;
    out.width = cairo_image_surface_get_width(surface);
    out.height = cairo_image_surface_get_height(surface);
    out.pixels.resize(size_t(out.width) * size_t(out.height) * 4);
    const unsigned char* data = cairo_image_surface_get_data(surface);
    const int stride = cairo_image_surface_get_stride(surface);
    for (int y = 0; y < out.height; ++y) {
        const auto* row = reinterpret_cast<const uint32_t*>(data + size_t(y) * size_t(stride));
        uint8_t* dst = out.pixels.data() + size_t(y) * size_t(out.width) * 4;
        for (int x = 0; x < out.width; ++x) {
            const uint32_t p = row[x];
            const uint32_t a = p >> 24;
            auto un = [a](uint32_t v) {
                return uint8_t(a ? std::min(255u, (v * 255 + a / 2) / a) : 0);
            };
            dst[4 * x + 0] = un((p >> 16) & 0xff);
            dst[4 * x + 1] = un((p >> 8) & 0xff);
            dst[4 * x + 2] = un(p & 0xff);
            dst[4 * x + 3] = uint8_t(a);
        }
    }
    return out;
}

// Text Cairo can draw: valid UTF-8 (it refuses anything else and stops drawing altogether);
// bytes of an invalid sequence become '?'.
std::string drawable(const std::string& s) {
    std::string out;
    out.reserve(s.size());
    for (size_t i = 0; i < s.size();) {
        const auto c = static_cast<unsigned char>(s[i]);
        const size_t n = c < 0x80         ? 1
                         : (c >> 5) == 6  ? 2
                         : (c >> 4) == 14 ? 3
                         : (c >> 3) == 30 ? 4
                                          : 0;
        bool ok = n > 0 && i + n <= s.size();
        for (size_t k = 1; ok && k < n; ++k)
            ok = (static_cast<unsigned char>(s[i + k]) >> 6) == 2;
        if (ok) {
            out.append(s, i, n);
            i += n;
        } else {
            out.push_back('?');
            ++i;
        }
    }
    return out;
}

// RGBA bytes as a new premultiplied ARGB32 image surface (null when Cairo cannot make one of
// that size); the caller destroys it.
cairo_surface_t* imageSurfaceFrom(const RgbaImage& image) {
    cairo_surface_t* surface =
        cairo_image_surface_create(CAIRO_FORMAT_ARGB32, image.width, image.height);
    if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(surface);
        return nullptr;
    }
    cairo_surface_flush(surface);
    unsigned char* data = cairo_image_surface_get_data(surface);
    const int stride = cairo_image_surface_get_stride(surface);
    for (int y = 0; y < image.height; ++y) {
        auto* row = reinterpret_cast<uint32_t*>(data + size_t(y) * size_t(stride));
        const uint8_t* src = image.pixels.data() + size_t(y) * size_t(image.width) * 4;
        for (int x = 0; x < image.width; ++x) {
            const uint32_t a = src[4 * x + 3];
            auto pre = [a](uint32_t v) { return (v * a + 127) / 255; };
            row[x] = (a << 24) | (pre(src[4 * x]) << 16) | (pre(src[4 * x + 1]) << 8) |
                     pre(src[4 * x + 2]);
        }
    }
    cairo_surface_mark_dirty(surface);
    return surface;
}

}  // namespace

struct PlotCanvas::Impl {
    cairo_surface_t* surface = nullptr;
    cairo_t* cr = nullptr;
    std::string svg;
    bool finished = false;
    ~Impl() {
        if (cr)
            cairo_destroy(cr);
        if (surface)
            cairo_surface_destroy(surface);
    }
};

PlotCanvas::PlotCanvas(int width, int height, Colour background, Kind kind)
    : m_impl(std::make_unique<Impl>()), m_width(std::max(1, width)), m_height(std::max(1, height)) {
    m_impl->surface =
        kind == Kind::Svg
            ? cairo_svg_surface_create_for_stream(appendTo, &m_impl->svg, m_width, m_height)
            : cairo_image_surface_create(CAIRO_FORMAT_ARGB32, m_width, m_height);
    if (kind == Kind::Svg)  // sizes in pixels, as the raster canvas (Cairo's default is pt)
        cairo_svg_surface_set_document_unit(m_impl->surface, CAIRO_SVG_UNIT_PX);
    m_impl->cr = cairo_create(m_impl->surface);
    setColour(m_impl->cr, background);
    cairo_paint(m_impl->cr);
}

PlotCanvas::~PlotCanvas() = default;

void PlotCanvas::fillRect(double x, double y, double w, double h, Colour c) {
    if (w <= 0 || h <= 0)
        return;
    setColour(m_impl->cr, c);
    cairo_rectangle(m_impl->cr, x, y, w, h);
    cairo_fill(m_impl->cr);
}

void PlotCanvas::line(double x0, double y0, double x1, double y1, Colour c, double lineWidth) {
    cairo_t* cr = m_impl->cr;
    setColour(cr, c);
    cairo_set_line_width(cr, lineWidth);
    // Odd widths on pixel centres stay crisp.
    const double half = std::fmod(lineWidth, 2.0) == 1.0 ? 0.5 : 0.0;
    cairo_move_to(cr, x0 + half, y0 + half);
    cairo_line_to(cr, x1 + half, y1 + half);
    cairo_stroke(cr);
}

void PlotCanvas::dot(double cx, double cy, double radius, Colour c) {
    setColour(m_impl->cr, c);
    cairo_arc(m_impl->cr, cx + 0.5, cy + 0.5, std::max(0.5, radius), 0, 2 * M_PI);
    cairo_fill(m_impl->cr);
}

void PlotCanvas::polyline(const double* x, const double* y, size_t count, Colour c,
                          double lineWidth) {
    cairo_t* cr = m_impl->cr;
    setColour(cr, c);
    cairo_set_line_width(cr, lineWidth);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    bool open = false;
    for (size_t i = 0; i < count; ++i) {
        if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
            open = false;
            continue;
        }
        if (open)
            cairo_line_to(cr, x[i], y[i]);
        else
            cairo_move_to(cr, x[i], y[i]);
        open = true;
    }
    cairo_stroke(cr);
}

double PlotCanvas::text(double x, double y, const std::string& utf8, Colour c, int scale,
                        Align align) {
    const std::string s = drawable(utf8);
    cairo_t* cr = m_impl->cr;
    setFont(cr, scale);
    cairo_font_extents_t font;
    cairo_font_extents(cr, &font);
    cairo_text_extents_t ext;
    cairo_text_extents(cr, s.c_str(), &ext);
    double left = x;
    if (align == Align::Centre)
        left = x - ext.x_advance / 2;
    else if (align == Align::Right)
        left = x - ext.x_advance;
    setColour(cr, c);
    cairo_move_to(cr, left, y + font.ascent * 0.8);
    cairo_show_text(cr, s.c_str());
    cairo_new_path(cr);
    return ext.x_advance;
}

double PlotCanvas::textWidth(const std::string& s, int scale) {
    cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1);
    cairo_t* cr = cairo_create(surface);
    setFont(cr, scale);
    cairo_text_extents_t ext;
    cairo_text_extents(cr, drawable(s).c_str(), &ext);
    cairo_destroy(cr);
    cairo_surface_destroy(surface);
    return ext.x_advance;
}

void PlotCanvas::blit(const RgbaImage& image, double x, double y) {
    if (image.width <= 0 || image.height <= 0 ||
        image.pixels.size() != size_t(image.width) * size_t(image.height) * 4)
        return;
    cairo_surface_t* source = imageSurfaceFrom(image);
    if (!source)
        return;
    cairo_set_source_surface(m_impl->cr, source, x, y);
    cairo_paint(m_impl->cr);
    cairo_surface_destroy(source);
}

RgbaImage PlotCanvas::image() const {
    if (cairo_surface_status(m_impl->surface) != CAIRO_STATUS_SUCCESS)
        return {};
    if (cairo_surface_get_type(m_impl->surface) == CAIRO_SURFACE_TYPE_IMAGE)
        return toRgba(m_impl->surface);
    cairo_surface_t* raster = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, m_width, m_height);
    cairo_t* cr = cairo_create(raster);
    cairo_set_source_surface(cr, m_impl->surface, 0, 0);
    cairo_paint(cr);
    cairo_destroy(cr);
    RgbaImage out = toRgba(raster);
    cairo_surface_destroy(raster);
    return out;
}

std::string PlotCanvas::svg() {
    if (cairo_surface_get_type(m_impl->surface) != CAIRO_SURFACE_TYPE_SVG)
        return {};
    if (!m_impl->finished) {
        cairo_surface_finish(m_impl->surface);
        m_impl->finished = true;
    }
    return m_impl->svg;
}

PlotCanvas::Colour PlotCanvas::codeColour(int code) {
    // HSV with the golden-angle hue walk and three value levels.
    const double h = std::fmod(code * 137.508, 360.0) / 60.0;
    const double s = 0.55, v = 0.70 + 0.12 * (code % 3);
    const double c = v * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = v - c;
    double r = 0, g = 0, b = 0;
    switch (int(h)) {
        case 0:
            r = c, g = x;
            break;
        case 1:
            r = x, g = c;
            break;
        case 2:
            g = c, b = x;
            break;
        case 3:
            g = x, b = c;
            break;
        case 4:
            r = x, b = c;
            break;
        default:
            r = c, b = x;
            break;
    }
    auto to8 = [](double u) { return uint8_t(std::clamp(std::lround(u * 255.0), 0L, 255L)); };
    return {to8(r + m), to8(g + m), to8(b + m)};
}

PlotCanvas::Colour PlotCanvas::heat(double v) {
    // Viridis at five stops, linearly interpolated.
    static const double stops[5][3] = {
        {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
    const double t = std::clamp(v, 0.0, 1.0) * 4.0;
    const int i = std::min(int(t), 3);
    const double f = t - i;
    auto mix = [&](int ch) {
        return uint8_t(std::lround(stops[i][ch] * (1 - f) + stops[i + 1][ch] * f));
    };
    return {mix(0), mix(1), mix(2)};
}

}  // namespace ls
