#include "core/track/trackoverlay.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include <Eigen/Geometry>

namespace ls {

namespace {

using Colour = std::array<uint8_t, 3>;

void plot(VideoFrame& f, int x, int y, const Colour& c) {
    if (x < 0 || y < 0 || x >= f.width || y >= f.height)
        return;
    uint8_t* p = &f.rgb[(size_t(y) * size_t(f.width) + size_t(x)) * 3];
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
}

void line(VideoFrame& f, double x0, double y0, double x1, double y1, const Colour& c) {
    const double len = std::max(std::fabs(x1 - x0), std::fabs(y1 - y0));
    if (!std::isfinite(len) || len > 4 * (f.width + f.height))
        return;
    const int n = std::max(1, int(std::ceil(len)));
    for (int i = 0; i <= n; ++i) {
        const double u = double(i) / n;
        plot(f, int(std::lround(x0 + u * (x1 - x0))), int(std::lround(y0 + u * (y1 - y0))), c);
    }
}

void dot(VideoFrame& f, double x, double y, int r, const Colour& c) {
    for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx)
            if (dx * dx + dy * dy <= r * r)
                plot(f, int(std::lround(x)) + dx, int(std::lround(y)) + dy, c);
}

// The polylines of the 68-point scheme: jaw, brows, nose bridge, nostrils, eyes, lips.
const std::vector<std::pair<int, int>>& contours() {
    static const std::vector<std::pair<int, int>> c = [] {
        std::vector<std::pair<int, int>> e;
        auto chain = [&](int a, int b, bool closed) {
            for (int i = a; i < b; ++i)
                e.emplace_back(i, i + 1);
            if (closed)
                e.emplace_back(b, a);
        };
        chain(0, 16, false);
        chain(17, 21, false);
        chain(22, 26, false);
        chain(27, 30, false);
        chain(31, 35, false);
        chain(36, 41, true);
        chain(42, 47, true);
        chain(48, 59, true);
        chain(60, 67, true);
        return e;
    }();
    return c;
}

}  // namespace

TrackOverlay::TrackOverlay(const MotionFitter& fitter) : m_fitter(fitter) {
    const Triangles& tris = fitter.face().triangles();
    std::map<std::pair<int, int>, size_t> index;
    for (int t = 0; t < tris.rows(); ++t)
        for (int k = 0; k < 3; ++k) {
            int a = tris(t, k), b = tris(t, (k + 1) % 3);
            if (a > b)
                std::swap(a, b);
            auto [it, inserted] = index.emplace(std::make_pair(a, b), m_edges.size());
            if (inserted)
                m_edges.push_back({a, b, t, -1});
            else
                m_edges[it->second].right = t;
        }
}

void TrackOverlay::draw(VideoFrame& frame, const SpeakerTrack& track, int t) const {
    if (t < 0 || t >= int(track.frames.size()) ||
        frame.rgb.size() != size_t(frame.width) * size_t(frame.height) * 3)
        return;
    const TrackedFrame& tf = track.frames[size_t(t)];
    const PinholeCamera& cam = track.camera;
    const Colour yellow{255, 220, 0}, green{0, 230, 60}, red{255, 40, 40}, blue{60, 140, 255};

    if (tf.valid) {
        // The posed mesh (expression and jaw; the rigid pose is the fit's) in the camera frame.
        std::vector<float> motion(kMotionDims, 0.0f);
        m_fitter.toMotion(tf.fit, motion.data());
        std::fill(motion.begin() + kRotationOffset, motion.begin() + kRotationOffset + 3, 0.0f);
        Vertices posed;
        m_fitter.face().pose(motion.data(), posed);
        const Eigen::MatrixX3d cam3 = m_fitter.toCamera(tf.fit, posed.cast<double>());
        const Triangles& tris = m_fitter.face().triangles();
        std::vector<char> front(size_t(tris.rows()));
        for (int i = 0; i < tris.rows(); ++i) {
            const Eigen::Vector3d a = cam3.row(tris(i, 0)), b = cam3.row(tris(i, 1)),
                                  c = cam3.row(tris(i, 2));
            // Camera frame is right-handed with y down: a triangle faces the camera when its
            // outward normal points towards the eye (negative dot with the viewing ray).
            front[size_t(i)] = ((b - a).cross(c - a)).dot(a) < 0;
        }
        auto px = [&](int v, double& x, double& y) {
            const double z = std::max(cam3(v, 2), 1e-6);
            x = cam.focal * cam3(v, 0) / z + cam.cx;
            y = cam.focal * cam3(v, 1) / z + cam.cy;
        };
        for (const Edge& e : m_edges) {
            const bool fl = front[size_t(e.left)];
            const bool fr = e.right >= 0 ? bool(front[size_t(e.right)]) : !fl;
            if (fl == fr)
                continue;
            double x0, y0, x1, y1;
            px(e.a, x0, y0);
            px(e.b, x1, y1);
            line(frame, x0, y0, x1, y1, yellow);
        }
        const Landmarks2D fitted = m_fitter.project(tf.fit, cam);
        for (const auto& [a, b] : contours())
            line(frame, fitted(a, 0), fitted(a, 1), fitted(b, 0), fitted(b, 1), yellow);
    }
    if (tf.box.width > 0) {
        const double x0 = tf.box.left, y0 = tf.box.top, x1 = x0 + tf.box.width,
                     y1 = y0 + tf.box.height;
        line(frame, x0, y0, x1, y0, blue);
        line(frame, x1, y0, x1, y1, blue);
        line(frame, x1, y1, x0, y1, blue);
        line(frame, x0, y1, x0, y0, blue);
    }
    if (tf.raw.cwiseAbs().sum() > 0)
        for (int i = 0; i < 68; ++i)
            dot(frame, tf.smoothed(i, 0), tf.smoothed(i, 1), 1, tf.valid ? green : red);
    // Confidence bar along the top edge.
    const int w = int(std::lround(tf.confidence * (frame.width - 1)));
    for (int y = 0; y < std::min(4, frame.height); ++y)
        for (int x = 0; x < frame.width; ++x)
            plot(frame, x, y, x <= w ? (tf.valid ? green : red) : Colour{40, 40, 40});
}

}  // namespace ls
