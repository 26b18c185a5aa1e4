#include "core/face/proxyhead.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "core/base/rng.h"

namespace ls {

namespace {

using Vec3 = Eigen::Vector3f;
constexpr float kPi = 3.14159265358979f;

float clamp01(float v) {
    return std::min(1.0f, std::max(0.0f, v));
}
// 0 at e0, 1 at e1 (e0 may exceed e1 for a falling edge).
float smoothstep(float e0, float e1, float x) {
    const float t = clamp01((x - e0) / (e1 - e0));
    return t * t * (3.0f - 2.0f * t);
}
float gauss(float d, float sigma) {
    return std::exp(-0.5f * d * d / (sigma * sigma));
}
float gauss2(float x, float y, float cx, float cy, float sx, float sy) {
    return gauss(x - cx, sx) * gauss(y - cy, sy);
}
// Smooth bump on [-1, 1]: (1 - t^2)^2, 0 outside.
float bump(float t) {
    const float a = 1.0f - t * t;
    return a > 0.0f ? a * a : 0.0f;
}

// Catmull-Rom through (ys[i], vs[i]), clamped at the ends.
template <size_t N>
float profile(const std::array<float, N>& ys, const std::array<float, N>& vs, float y) {
    if (y <= ys[0])
        return vs[0];
    if (y >= ys[N - 1])
        return vs[N - 1];
    size_t i = 0;
    while (i + 2 < N && y > ys[i + 1])
        ++i;
    const float t = (y - ys[i]) / (ys[i + 1] - ys[i]);
    const float p0 = vs[i > 0 ? i - 1 : 0], p1 = vs[i], p2 = vs[i + 1],
                p3 = vs[std::min(i + 2, N - 1)];
    return 0.5f * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t * t +
                   (-p0 + 3 * p1 - 3 * p2 + p3) * t * t * t);
}

// Key heights and sizes (metres), the proportions of FACE.md.
constexpr float kCrownY = 0.120f;
constexpr float kCapStartY = 0.045f;
constexpr float kEyeY = 0.004f;
constexpr float kEyeX = 0.032f;
constexpr float kEyeRadius = 0.0118f;
constexpr float kBrowY = 0.026f;
constexpr float kNoseTipY = -0.022f;
constexpr float kMouthY = -0.057f;
constexpr float kMouthHalf = 0.025f;
constexpr float kChinY = -0.104f;
constexpr float kNeckBottomY = -0.200f;

// Hand-authored loft profiles of the head over height y (up to kCapStartY); below the jaw line
// the head blends into the neck (see sectionPoint).
constexpr std::array<float, 14> kProfileY{-0.200f, -0.150f, -0.130f, -0.115f, -0.105f,
                                          -0.095f, -0.085f, -0.070f, -0.050f, -0.030f,
                                          -0.010f, 0.010f,  0.030f,  0.045f};
// Half width of the cross-section.
constexpr std::array<float, 14> kHalfWidth{0.030f, 0.030f, 0.032f, 0.036f, 0.042f, 0.048f, 0.053f,
                                           0.059f, 0.065f, 0.069f, 0.071f, 0.073f, 0.074f, 0.074f};
// Front (face) depth at the midline, before the relief.
constexpr std::array<float, 14> kFrontZ{0.080f, 0.080f, 0.082f, 0.085f, 0.087f, 0.087f, 0.087f,
                                        0.087f, 0.088f, 0.089f, 0.090f, 0.090f, 0.090f, 0.088f};
// Back of the head (negative).
constexpr std::array<float, 14> kBackZ{-0.080f, -0.080f, -0.080f, -0.080f, -0.080f,
                                       -0.080f, -0.082f, -0.084f, -0.090f, -0.098f,
                                       -0.102f, -0.103f, -0.101f, -0.099f};
// How much the front of the section narrows (the V of the jaw towards the chin).
constexpr std::array<float, 14> kTaper{0.30f, 0.30f, 0.30f, 0.30f, 0.30f, 0.28f, 0.24f,
                                       0.18f, 0.10f, 0.04f, 0.0f,  0.0f,  0.0f,  0.0f};

// The jaw line: the height below which the section is neck, over |phi| (0 front .. pi back).
float jawLineY(float phi) {
    const float a = std::fabs(phi);
    if (a < 1.35f)  // chin to the jaw angle below the ear
        return kChinY - 0.004f + (-0.075f - (kChinY - 0.004f)) * std::pow(a / 1.35f, 1.6f);
    return -0.075f + 0.030f * std::min(1.0f, (a - 1.35f) / 1.2f);  // up to the skull base
}

// The cross-section point at height y, angle phi (0 = front, +pi/2 = subject's left), with the
// cap scale s (1 below the cap). Returns x and z.
void sectionPoint(float y, float s, float phi, float& x, float& z) {
    const float yy = std::min(y, kCapStartY);
    const float w = profile(kProfileY, kHalfWidth, yy) * s;
    const float zf = profile(kProfileY, kFrontZ, yy) * s;
    const float zb = profile(kProfileY, kBackZ, yy) * s;
    const float taper = profile(kProfileY, kTaper, yy);
    const float sn = std::sin(phi), cs = std::cos(phi);
    const float e = 2.0f / 2.5f;  // superellipse: a slightly boxy head
    const float ps = (sn < 0 ? -1.0f : 1.0f) * std::pow(std::fabs(sn), e);
    const float pc = (cs < 0 ? -1.0f : 1.0f) * std::pow(std::fabs(cs), e);
    const float c = std::max(0.0f, cs);
    const float hx = w * ps * (1.0f - taper * c * c);
    const float hz = (cs >= 0 ? zf : -zb) * pc;
    // The neck: an ellipse a little behind the centre.
    // It widens towards the shoulders at the bottom.
    const float spread = 1.0f + 0.35f * smoothstep(-0.150f, -0.200f, y) * std::fabs(sn);
    const float nx = 0.056f * sn * spread, nz = -0.008f + (cs >= 0 ? 0.050f : 0.050f) * cs;
    const float jl = jawLineY(phi);
    const float b = smoothstep(jl - 0.010f, jl + 0.003f, y);
    x = nx + (hx - nx) * b;
    z = nz + (hz - nz) * b;
}

// The brow centre line: height of the brow over |x|, 0 outside [0.012, 0.058].
float browCentreY(float ax) {
    const float t = (ax - 0.012f) / 0.046f;
    return kBrowY + 0.006f * std::sin(kPi * std::min(1.0f, std::max(0.0f, t)) * 0.85f);
}
float browMask(float x, float y) {
    const float ax = std::fabs(x);
    if (ax < 0.008f || ax > 0.064f)
        return 0.0f;
    const float t = (ax - 0.012f) / 0.046f;
    const float half = 0.0042f - 0.0022f * clamp01(t);
    const float d = std::fabs(y - browCentreY(ax));
    return smoothstep(half + 0.0012f, half - 0.0008f, d) * smoothstep(0.008f, 0.014f, ax) *
           smoothstep(0.064f, 0.056f, ax);
}

// Upper and lower vermilion borders over x (|x| < kMouthHalf), relative to kMouthY.
float upperLipBorder(float x) {
    const float t = std::fabs(x) / kMouthHalf;
    const float cupid = 0.0012f * gauss(std::fabs(x) - 0.006f, 0.003f) - 0.0008f * gauss(x, 0.002f);
    return (0.0072f + cupid) * std::sqrt(std::max(0.0f, 1.0f - t * t));
}
float lowerLipBorder(float x) {
    const float t = std::fabs(x) / kMouthHalf;
    return -0.0090f * std::pow(std::max(0.0f, 1.0f - t * t), 0.7f);
}

// Frontal relief (z offset) of the face features at (x, y). `withSockets` false leaves out the
// eye sockets (used to place the eyeballs).
float faceRelief(float x, float y, bool withSockets) {
    const float ax = std::fabs(x);
    float dz = 0.0f;
    // Nose: a ridge from the bridge to the tip, then the underside back to the philtrum.
    {
        float p = 0.0f;
        if (y > 0.030f)
            p = 0.0f;
        else if (y > 0.012f)
            p = 0.006f * smoothstep(0.030f, 0.012f, y);
        else if (y > kNoseTipY)
            p = 0.006f + 0.020f * (0.012f - y) / (0.012f - kNoseTipY);
        else
            p = 0.026f * smoothstep(-0.035f, kNoseTipY, y);
        const float sigma = 0.0068f + 0.0032f * clamp01((0.012f - y) / (0.012f - kNoseTipY));
        dz += p * gauss(x, sigma);
        dz += 0.004f * gauss2(x, y, 0.0f, kNoseTipY + 0.001f, 0.006f, 0.005f);  // tip
        dz += 0.007f * gauss2(ax, y, 0.013f, -0.027f, 0.005f, 0.005f);          // alae
    }
    // Brow ridge and glabella.
    dz += 0.005f * gauss2(ax, y, 0.030f, kBrowY + 0.002f, 0.020f, 0.008f);
    dz += 0.003f * gauss2(x, y, 0.0f, 0.018f, 0.010f, 0.008f);
    // Eye sockets.
    if (withSockets)
        dz -= 0.012f * gauss2(ax, y, kEyeX, kEyeY + 0.001f, 0.0125f, 0.0085f);
    // Cheekbones and the cheeks beside the nose.
    dz += 0.006f * gauss2(ax, y, 0.046f, -0.018f, 0.013f, 0.012f);
    dz += 0.003f * gauss2(ax, y, 0.028f, -0.035f, 0.012f, 0.012f);
    // Nasolabial groove.
    dz -= 0.0015f * gauss(ax - (0.020f + 0.3f * (-0.035f - y)), 0.003f) *
          smoothstep(-0.025f, -0.035f, y) * smoothstep(-0.075f, -0.060f, y);
    // Lips: upper lip (with philtrum) and lower lip; a crease where they meet.
    dz += 0.0055f * gauss(x, 0.017f) * gauss(y - (kMouthY + 0.0045f), 0.0045f);
    dz += 0.0020f * gauss(x, 0.006f) * gauss(y - (kMouthY + 0.014f), 0.007f);
    dz += 0.0055f * gauss(x, 0.015f) * gauss(y - (kMouthY - 0.0060f), 0.0050f);
    dz -= 0.0012f * gauss(x, 0.020f) * gauss(y - kMouthY, 0.0015f);
    // Mentolabial sulcus and chin.
    dz -= 0.0025f * gauss2(x, y, 0.0f, kMouthY - 0.018f, 0.016f, 0.004f);
    dz += 0.0060f * gauss2(x, y, 0.0f, kChinY + 0.018f, 0.016f, 0.010f);
    return dz;
}

// Ear: outward offset on the side of the head at (y, z).
float earOffset(float y, float z) {
    const float ye = -0.006f, ze = -0.014f;
    const float r = std::pow((y - ye) / 0.030f, 2.0f) + std::pow((z - ze) / 0.014f, 2.0f);
    float d = 0.011f * smoothstep(1.0f, 0.55f, r);
    const float rc = std::pow((y - ye + 0.004f) / 0.012f, 2.0f) + std::pow((z - ze) / 0.006f, 2.0f);
    d -= 0.006f * smoothstep(1.0f, 0.3f, rc);
    return d;
}

// Where the hair starts over the column angle phi (|phi| in [0, pi]).
float hairlineY(float phi) {
    const float a = std::fabs(phi) / kPi;  // 0 front .. 1 back
    if (a < 0.22f)
        return 0.088f - 0.10f * a;
    if (a < 0.62f)
        return 0.066f - 0.11f * (a - 0.22f);
    return 0.022f - 0.24f * (a - 0.62f);
}

const Vec3 kSkin(0.86f, 0.67f, 0.56f);
const Vec3 kLip(0.70f, 0.36f, 0.35f);
const Vec3 kLipLine(0.38f, 0.16f, 0.16f);
const Vec3 kBrow(0.22f, 0.15f, 0.11f);
const Vec3 kHair(0.20f, 0.14f, 0.10f);
const Vec3 kSclera(0.93f, 0.91f, 0.88f);
const Vec3 kIris(0.30f, 0.22f, 0.16f);
const Vec3 kPupil(0.03f, 0.03f, 0.03f);
const Vec3 kLash(0.10f, 0.07f, 0.06f);
const Vec3 kMouthDark(0.12f, 0.04f, 0.04f);
const Vec3 kTeeth(0.90f, 0.88f, 0.80f);

struct Mesh {
    std::vector<Vec3> pos;
    std::vector<Vec3> col;
    std::vector<ProxyHead::Part> part;
    std::vector<int> side;     // +1 upper-lip side of the mouth slit, -1 lower side, 0 elsewhere
    std::vector<int> eye;      // 0 right (-x), 1 left (+x), -1 none (eyeballs and lids only)
    std::vector<float> blink;  // for upper lid vertices: closing rotation (rad) at blink 1.5
    std::vector<std::array<int, 3>> tris;

    int add(const Vec3& p, const Vec3& c, ProxyHead::Part pt) {
        pos.push_back(p);
        col.push_back(c);
        part.push_back(pt);
        side.push_back(0);
        eye.push_back(-1);
        blink.push_back(0.0f);
        return int(pos.size()) - 1;
    }
    void quad(int a, int b, int c, int d) {  // a b c d counter-clockwise from outside
        tris.push_back({a, b, c});
        tris.push_back({a, c, d});
    }
};

struct SkinGrid {
    int rows = 0, cols = 0;
    int mouthRow = 0;
    std::vector<int> id;             // rows x cols, the upper (or only) copy
    std::vector<int> lowerId;        // rows x cols, the lower-lip copy on the mouth row (else = id)
    std::vector<float> phi;          // per column
    int mouthCornerCol[2] = {0, 0};  // right (-x) and left (+x) corner columns
    int pole = 0;
};

float columnPhi(int c, int cols) {
    const float u = -1.0f + 2.0f * float(c) / float(cols);
    return kPi * (0.45f * u + 0.55f * u * u * u);  // dense at the front, sparse at the back
}

SkinGrid buildSkin(Mesh& m) {
    SkinGrid g;
    // Row heights: coarse in the neck, fine over the face; then the cap rows by angle.
    std::vector<std::pair<float, float>> rows;  // (y, cap scale)
    for (float y = kNeckBottomY; y < kCapStartY - 1e-6f;) {
        rows.push_back({y, 1.0f});
        const float step = y < -0.140f ? 0.008f : (y < -0.085f || y > 0.02f ? 0.003f : 0.002f);
        y += step;
    }
    // Snap the row nearest the mouth onto it: the mouth slit runs along that row.
    size_t best = 0;
    for (size_t i = 0; i < rows.size(); ++i)
        if (std::fabs(rows[i].first - kMouthY) < std::fabs(rows[best].first - kMouthY))
            best = i;
    rows[best].first = kMouthY;
    g.mouthRow = int(best);
    const float capH = kCrownY - kCapStartY;
    const int capRows = 16;
    for (int i = 0; i < capRows; ++i) {
        const float psi = (0.5f * kPi) * float(i) / float(capRows) * 0.97f;
        rows.push_back({kCapStartY + capH * std::sin(psi), std::cos(psi)});
    }
    g.rows = int(rows.size());
    g.cols = 80;
    g.id.assign(size_t(g.rows * g.cols), -1);
    g.phi.resize(size_t(g.cols));
    for (int c = 0; c < g.cols; ++c)
        g.phi[size_t(c)] = columnPhi(c, g.cols);

    for (int r = 0; r < g.rows; ++r) {
        const float y = rows[size_t(r)].first, s = rows[size_t(r)].second;
        for (int c = 0; c < g.cols; ++c) {
            const float phi = g.phi[size_t(c)];
            float x, z;
            sectionPoint(y, s, phi, x, z);
            const float cs = std::cos(phi), sn = std::sin(phi);
            const float front = smoothstep(0.25f, 0.75f, cs);
            z += front * faceRelief(x, y, true);
            // Ears on the sides.
            const float side = smoothstep(0.75f, 0.95f, std::fabs(sn));
            if (side > 0.0f)
                x += (sn < 0 ? -1.0f : 1.0f) * side * earOffset(y, z);
            // Hair: a few millimetres of volume above the hairline.
            const float hair = smoothstep(hairlineY(phi) - 0.004f, hairlineY(phi) + 0.006f, y);
            const Vec3 normalXZ = Vec3(x, 0.0f, z).normalized();
            Vec3 p(x, y, z);
            p += 0.004f * hair * (normalXZ + Vec3(0, 0.6f * s * (y > kCapStartY), 0)).normalized();
            // Colour: skin, brows, lips, hair.
            Vec3 col = kSkin;
            // Gentle rosy cheeks, darker eye sockets (helps the face read and be detected).
            col = col.cwiseProduct(Vec3(1.0f, 1.0f, 1.0f) -
                                   0.10f * gauss2(std::fabs(x), y, kEyeX, kEyeY, 0.014f, 0.010f) *
                                       Vec3(1.0f, 1.2f, 1.2f) * front);
            col += 0.05f * gauss2(std::fabs(x), y, 0.045f, -0.030f, 0.012f, 0.010f) * front *
                   Vec3(0.6f, -0.3f, -0.3f);
            col += (kBrow - col) * (browMask(x, y) * front);
            if (std::fabs(x) < kMouthHalf + 0.002f) {
                const float up = upperLipBorder(x), lo = lowerLipBorder(x);
                const float dy = y - kMouthY;
                float lip = 0.0f;
                if (dy >= 0.0f)
                    lip = smoothstep(up + 0.0012f, up - 0.0008f, dy);
                else
                    lip = smoothstep(lo - 0.0012f, lo + 0.0008f, dy);
                lip *= smoothstep(kMouthHalf + 0.002f, kMouthHalf - 0.003f, std::fabs(x));
                col += (kLip - col) * (lip * front);
            }
            // Nostrils: dark under the nose.
            col *=
                1.0f - 0.38f * gauss2(std::fabs(x), y, 0.0072f, -0.0315f, 0.0024f, 0.0015f) * front;
            col += (kHair - col) * hair;
            const int id = m.add(p, col, ProxyHead::Part::Skin);
            g.id[size_t(r * g.cols + c)] = id;
        }
    }
    // The crown pole.
    {
        const Vec3 p(0.0f, kCrownY + 0.004f, 0.0f);
        g.pole = m.add(p, kHair, ProxyHead::Part::Skin);
    }
    // The mouth slit: duplicate the mouth row's vertices between the corners.
    g.lowerId = g.id;
    const int rm = g.mouthRow;
    int minC = -1, maxC = -1;
    for (int c = 0; c < g.cols; ++c) {
        const int v = g.id[size_t(rm * g.cols + c)];
        if (std::cos(g.phi[size_t(c)]) > 0.0f && std::fabs(m.pos[size_t(v)].x()) < kMouthHalf) {
            if (minC < 0)
                minC = c;
            maxC = c;
        }
    }
    g.mouthCornerCol[0] = minC - 1;
    g.mouthCornerCol[1] = maxC + 1;
    for (int c = minC; c <= maxC; ++c) {
        const int v = g.id[size_t(rm * g.cols + c)];
        const int copy = m.add(m.pos[size_t(v)], m.col[size_t(v)], ProxyHead::Part::Skin);
        g.lowerId[size_t(rm * g.cols + c)] = copy;
    }
    // Sides of the slit for the sided blendshapes, and the lip line colour.
    for (int r = 0; r < g.rows; ++r)
        for (int c = g.mouthCornerCol[0]; c <= g.mouthCornerCol[1]; ++c) {
            const int v = g.id[size_t(r * g.cols + c)];
            const int vl = g.lowerId[size_t(r * g.cols + c)];
            const bool corner = c == g.mouthCornerCol[0] || c == g.mouthCornerCol[1];
            if (corner)
                continue;
            if (r > rm)
                m.side[size_t(v)] = 1;
            else if (r < rm)
                m.side[size_t(v)] = -1;
            else {
                m.side[size_t(v)] = 1;
                m.side[size_t(vl)] = -1;
                m.col[size_t(v)] = kLipLine;
                m.col[size_t(vl)] = kLipLine;
            }
        }
    m.col[size_t(g.id[size_t(rm * g.cols + g.mouthCornerCol[0])])] = kLipLine;
    m.col[size_t(g.id[size_t(rm * g.cols + g.mouthCornerCol[1])])] = kLipLine;

    // Triangles: quads between rows r and r + 1; below the mouth row use the lower copy.
    for (int r = 0; r + 1 < g.rows; ++r)
        for (int c = 0; c < g.cols; ++c) {
            const int c1 = (c + 1) % g.cols;
            // A quad's bottom row uses the upper copy of the mouth row, its top row the lower.
            auto below = [&](int rr, int cc) { return g.id[size_t(rr * g.cols + cc)]; };
            auto above = [&](int rr, int cc) { return g.lowerId[size_t(rr * g.cols + cc)]; };
            const int a = below(r, c), b = below(r, c1);
            const int cc = above(r + 1, c1), d = above(r + 1, c);
            m.quad(a, b, cc, d);
        }
    for (int c = 0; c < g.cols; ++c) {
        const int c1 = (c + 1) % g.cols;
        const int r = g.rows - 1;
        m.tris.push_back({g.id[size_t(r * g.cols + c)], g.id[size_t(r * g.cols + c1)], g.pole});
    }
    return g;
}

// A UV sphere with its pole along +z (the gaze): pupil and iris are rings around the pole.
void buildEyeball(Mesh& m, const Vec3& centre, int eye) {
    const std::vector<float> ring{0.0f,  0.10f, 0.19f, 0.21f, 0.32f, 0.43f, 0.45f, 0.62f,
                                  0.85f, 1.10f, 1.40f, 1.75f, 2.10f, 2.50f, kPi};
    const int seg = 28;
    std::vector<int> ids;
    for (size_t i = 0; i < ring.size(); ++i) {
        const float th = ring[i];
        const Vec3 col = th < 0.195f ? kPupil : (th < 0.44f ? kIris : kSclera);
        const int n = (i == 0 || i + 1 == ring.size()) ? 1 : seg;
        for (int k = 0; k < n; ++k) {
            const float a = 2.0f * kPi * float(k) / float(seg);
            const Vec3 p = centre + kEyeRadius * Vec3(std::sin(th) * std::cos(a),
                                                      std::sin(th) * std::sin(a), std::cos(th));
            const int id = m.add(p, col, ProxyHead::Part::Eyeball);
            m.eye[size_t(id)] = eye;
            ids.push_back(id);
        }
    }
    auto at = [&](size_t i, int k) {
        if (i == 0)
            return ids[0];
        if (i + 1 == ring.size())
            return ids.back();
        return ids[1 + (i - 1) * size_t(seg) + size_t((k + seg) % seg)];
    };
    for (size_t i = 0; i + 1 < ring.size(); ++i)
        for (int k = 0; k < seg; ++k) {
            // Outward: increasing polar angle moves away from the pole, increasing a turns
            // counter-clockwise seen from the front.
            const int a = at(i, k), b = at(i + 1, k), c = at(i + 1, k + 1), d = at(i, k + 1);
            if (i == 0)
                m.tris.push_back({a, b, c});
            else if (i + 2 == ring.size())
                m.tris.push_back({a, b, d});
            else
                m.quad(a, b, c, d);
        }
}

constexpr float kLidAzimuth = 1.15f;  // half the eye opening's angular width (rad)
float upperMargin(float a) {
    return 0.33f * (1.0f - std::pow(a / kLidAzimuth, 2.0f)) + 0.02f;
}
float lowerMargin(float a) {
    return -0.28f * (1.0f - std::pow(a / kLidAzimuth, 2.0f)) + 0.02f;
}

struct LidInfo {
    std::vector<int> upperMarginIds;  // by azimuth, -x to +x
    std::vector<int> lowerMarginIds;
};

// Eyelid shells on spheres just outside the eyeball. The upper lid's blink rotation is stored
// per vertex (largest at the margin).
LidInfo buildLids(Mesh& m, const Vec3& centre, int eye) {
    LidInfo info;
    const int na = 18, ne = 9;
    const float topE = 1.25f, bottomE = -1.05f;
    const float ru = kEyeRadius + 0.0014f, rl = kEyeRadius + 0.0010f;
    const float aMax = kLidAzimuth + 0.35f;
    auto sph = [&](float r, float a, float e) {
        return Vec3(centre +
                    r * Vec3(std::cos(e) * std::sin(a), std::sin(e), std::cos(e) * std::cos(a)));
    };
    // Upper lid: rows from the margin (j = 0) up to the top.
    std::vector<int> up(size_t((na + 1) * (ne + 1)));
    for (int i = 0; i <= na; ++i) {
        const float a = -aMax + 2.0f * aMax * float(i) / float(na);
        const float ac = std::max(-kLidAzimuth, std::min(kLidAzimuth, a));
        const float e0 = upperMargin(ac) - 0.03f * std::max(0.0f, std::fabs(a) - kLidAzimuth);
        for (int j = 0; j <= ne; ++j) {
            const float t = float(j) / float(ne);
            const float e = e0 + (topE - e0) * t;
            const Vec3 col =
                j == 0 ? kLash : (j == 1 ? Vec3(0.5f * (kLash + kSkin)) : Vec3(kSkin * 0.97f));
            const int id = m.add(sph(ru, a, e), col, ProxyHead::Part::UpperLid);
            m.eye[size_t(id)] = eye;
            // Closing: the margin travels down to just past the lower margin; rows above
            // follow less.
            const float close = (upperMargin(ac) - lowerMargin(ac)) + 0.06f;
            m.blink[size_t(id)] = close * std::pow(1.0f - t, 1.5f);
            up[size_t(i * (ne + 1) + j)] = id;
            if (j == 0)
                info.upperMarginIds.push_back(id);
        }
    }
    for (int i = 0; i < na; ++i)
        for (int j = 0; j < ne; ++j) {
            const int a = up[size_t(i * (ne + 1) + j)], b = up[size_t((i + 1) * (ne + 1) + j)];
            const int c = up[size_t((i + 1) * (ne + 1) + j + 1)],
                      d = up[size_t(i * (ne + 1) + j + 1)];
            m.quad(a, b, c, d);  // +azimuth (x) then +elevation (y): outward
        }
    // Lower lid: rows from the bottom (j = 0) up to the margin (j = ne).
    std::vector<int> lo(size_t((na + 1) * (ne + 1)));
    for (int i = 0; i <= na; ++i) {
        const float a = -aMax + 2.0f * aMax * float(i) / float(na);
        const float ac = std::max(-kLidAzimuth, std::min(kLidAzimuth, a));
        const float e1 = lowerMargin(ac) + 0.03f * std::max(0.0f, std::fabs(a) - kLidAzimuth);
        for (int j = 0; j <= ne; ++j) {
            const float t = float(j) / float(ne);
            const float e = bottomE + (e1 - bottomE) * t;
            const Vec3 col = j == ne ? Vec3(0.62f, 0.42f, 0.38f) : Vec3(kSkin * 0.97f);
            const int id = m.add(sph(rl, a, e), col, ProxyHead::Part::LowerLid);
            m.eye[size_t(id)] = eye;
            lo[size_t(i * (ne + 1) + j)] = id;
            if (j == ne)
                info.lowerMarginIds.push_back(id);
        }
    }
    for (int i = 0; i < na; ++i)
        for (int j = 0; j < ne; ++j) {
            const int a = lo[size_t(i * (ne + 1) + j)], b = lo[size_t((i + 1) * (ne + 1) + j)];
            const int c = lo[size_t((i + 1) * (ne + 1) + j + 1)],
                      d = lo[size_t(i * (ne + 1) + j + 1)];
            m.quad(a, b, c, d);
        }
    return info;
}

// The dark mouth cavity (an ellipsoid seen from inside) and a row of upper and lower teeth.
void buildMouth(Mesh& m, float lipZ) {
    const Vec3 c(0.0f, kMouthY - 0.003f, lipZ - 0.032f);
    const Vec3 r(0.027f, 0.017f, 0.022f);
    const int nu = 20, nv = 10;
    std::vector<int> ids;
    for (int j = 0; j <= nv; ++j) {
        const float th = kPi * float(j) / float(nv);
        for (int i = 0; i < nu; ++i) {
            const float ph = 2.0f * kPi * float(i) / float(nu);
            const Vec3 p = c + Vec3(r.x() * std::sin(th) * std::sin(ph), r.y() * std::cos(th),
                                    r.z() * std::sin(th) * std::cos(ph));
            ids.push_back(m.add(p, kMouthDark, ProxyHead::Part::MouthInterior));
        }
    }
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const int i1 = (i + 1) % nu;
            // Facing inwards: the cavity is seen from inside.
            m.quad(ids[size_t(j * nu + i)], ids[size_t(j * nu + i1)],
                   ids[size_t((j + 1) * nu + i1)], ids[size_t((j + 1) * nu + i)]);
        }
    // Teeth: two curved strips behind the lips.
    const float tz = lipZ - 0.0075f, tr = 0.026f;
    for (int row = 0; row < 2; ++row) {
        const float y0 = row == 0 ? kMouthY + 0.0085f : kMouthY - 0.0015f;
        const float y1 = row == 0 ? kMouthY + 0.0010f : kMouthY - 0.0085f;
        const int n = 12;
        std::vector<int> top, bot;
        for (int i = 0; i <= n; ++i) {
            const float a = -0.75f + 1.5f * float(i) / float(n);
            const float x = tr * std::sin(a), z = tz - tr * (1.0f - std::cos(a));
            const Vec3 col = kTeeth * (1.0f - 0.25f * std::fabs(a));
            top.push_back(m.add(Vec3(x, y0, z), col, ProxyHead::Part::Teeth));
            bot.push_back(m.add(Vec3(x, y1, z), col, ProxyHead::Part::Teeth));
        }
        for (int i = 0; i < n; ++i)
            m.quad(bot[size_t(i)], bot[size_t(i + 1)], top[size_t(i + 1)], top[size_t(i)]);
    }
}

}  // namespace

ProxyHead::ProxyHead() {
    Mesh m;
    const SkinGrid g = buildSkin(m);

    // Eyeballs: placed from the face surface without the sockets.
    Vec3 eyeCentre[2];
    for (int e = 0; e < 2; ++e) {
        const float ex = e == 0 ? -kEyeX : kEyeX;
        float lo = 0.0f, hi = 0.5f * kPi, x = 0, z = 0;
        for (int it = 0; it < 40; ++it) {
            const float mid = 0.5f * (lo + hi);
            sectionPoint(kEyeY, 1.0f, mid, x, z);
            (x < kEyeX ? lo : hi) = mid;
        }
        sectionPoint(kEyeY, 1.0f, lo, x, z);
        const float faceZ = z + faceRelief(kEyeX, kEyeY, false);
        eyeCentre[e] = Vec3(ex, kEyeY, faceZ - kEyeRadius - 0.0025f);
    }
    const int eyeballStart = int(m.pos.size());
    buildEyeball(m, eyeCentre[0], 0);
    buildEyeball(m, eyeCentre[1], 1);
    (void)eyeballStart;
    LidInfo lids[2] = {buildLids(m, eyeCentre[0], 0), buildLids(m, eyeCentre[1], 1)};

    const int midCol = g.cols / 2;  // phi = 0
    const float lipZ = m.pos[size_t(g.id[size_t(g.mouthRow * g.cols + midCol)])].z();
    buildMouth(m, lipZ);

    const int n = int(m.pos.size());
    m_neutral.resize(n, 3);
    m_colors.resize(n, 3);
    m_parts = m.part;
    for (int i = 0; i < n; ++i) {
        m_neutral.row(i) = m.pos[size_t(i)].transpose();
        m_colors.row(i) = m.col[size_t(i)].cwiseMax(0.0f).cwiseMin(1.0f).transpose();
    }
    m_triangles.resize(Eigen::Index(m.tris.size()), 3);
    for (size_t t = 0; t < m.tris.size(); ++t)
        for (int k = 0; k < 3; ++k)
            m_triangles(Eigen::Index(t), k) = m.tris[t][size_t(k)];

    // Joints.
    m_jawJoint = Vec3(0.0f, -0.020f, 0.000f);
    m_neckPivot = Vec3(0.0f, -0.075f, -0.010f);

    // Skinning weights.
    m_jawWeight = Eigen::VectorXf::Zero(n);
    m_headWeight = Eigen::VectorXf::Ones(n);
    for (int i = 0; i < n; ++i) {
        const Vec3 p = m.pos[size_t(i)];
        const Part part = m.part[size_t(i)];
        float wj = 0.0f;
        if (part == Part::Skin) {
            const float ax = std::fabs(p.x());
            const float beyond = std::max(0.0f, ax - kMouthHalf);
            const float yb =
                kMouthY +
                (ax <= kMouthHalf ? 0.0f : std::min(1.0f, beyond / 0.040f) * (-0.030f - kMouthY));
            const float h = 0.0015f + 0.35f * beyond;
            if (m.side[size_t(i)] != 0)
                wj = m.side[size_t(i)] < 0 ? 1.0f : 0.0f;
            else
                wj = smoothstep(yb + h, yb - h, p.y());
            // Nothing above the nose tip follows the jaw; nor the back of the head and neck.
            wj *= smoothstep(-0.020f, 0.030f, p.z()) * smoothstep(-0.145f, -0.110f, p.y()) *
                  smoothstep(kNoseTipY, kNoseTipY - 0.010f, p.y());
            m_headWeight(i) = smoothstep(-0.165f, -0.105f, p.y());
        } else if (part == Part::MouthInterior) {
            wj = smoothstep(kMouthY + 0.004f, kMouthY - 0.010f, p.y());
        } else if (part == Part::Teeth) {
            wj = p.y() < kMouthY ? 1.0f : 0.0f;
        }
        m_jawWeight(i) = wj;
    }

    // Expression blendshapes: (3V) x 50.
    m_blendshapes = Eigen::MatrixXf::Zero(3 * n, kExpressionDims);
    auto set = [&](int k, int v, const Vec3& d) { m_blendshapes.block<3, 1>(3 * v, k) += d; };
    for (int i = 0; i < n; ++i) {
        const Vec3 p = m.pos[size_t(i)];
        const Part part = m.part[size_t(i)];
        const float x = p.x(), y = p.y(), ax = std::fabs(x);
        const float sx = x < 0 ? -1.0f : 1.0f;
        const bool skin = part == Part::Skin;
        const float front = smoothstep(0.02f, 0.06f, p.z());
        const int side = m.side[size_t(i)];
        // 0: mouth open. Lips part: lower lip down, upper lip up, corners stay.
        if (skin && side != 0) {
            const float c = bump(x / (kMouthHalf + 0.001f));
            if (side < 0)
                set(0, i, c * gauss(y - kMouthY, 0.014f) * Vec3(0.0f, -0.0085f, -0.0015f));
            else
                set(0, i, c * gauss(y - kMouthY, 0.008f) * Vec3(0.0f, 0.0025f, 0.0f));
        }
        if (skin && side == 0 && y < kMouthY && front > 0.0f) {
            // The chin drops a little with the lips (continuous at the corners: no side there).
            set(0, i,
                front * gauss(x, 0.03f) * smoothstep(kMouthY, kMouthY - 0.02f, y) *
                    smoothstep(-0.14f, -0.10f, y) * Vec3(0.0f, -0.003f, 0.0f));
        }
        // 1: smile. Corners up, back and out; cheeks up.
        if (skin && front > 0.0f) {
            const float gc = gauss(ax - kMouthHalf, 0.012f) * gauss(y - kMouthY, 0.012f);
            set(1, i, front * gc * Vec3(0.0035f * sx, 0.0050f, -0.0030f));
            const float gk = gauss2(ax, y, 0.040f, -0.030f, 0.014f, 0.014f);
            set(1, i, front * gk * Vec3(0.0008f * sx, 0.0022f, 0.0018f));
        }
        // 2: brow raise.
        if ((skin || part == Part::UpperLid) && front > 0.0f && y > kEyeY - 0.01f) {
            const float d = y - (kBrowY + 0.002f);
            const float g = d < 0 ? gauss(d, 0.008f) : gauss(d, 0.022f);
            const float lat = smoothstep(0.075f, 0.055f, ax);
            set(2, i, front * lat * g * Vec3(0.0f, 0.0060f, 0.0004f));
        }
        // 3: blink. Upper lid rotates down about the eye centre's x axis (1.5 = closed).
        if (part == Part::UpperLid) {
            const Vec3 c = eyeCentre[m.eye[size_t(i)]];
            const float ang = m.blink[size_t(i)];
            const Eigen::Matrix3f rot =
                Eigen::AngleAxisf(ang, Vec3::UnitX()).toRotationMatrix();  // +x: down in front
            const Vec3 target = c + rot * (p - c);
            set(3, i, (target - p) / 1.5f);
        }
        if (part == Part::LowerLid) {
            const float e =
                std::asin(std::max(-1.0f, std::min(1.0f, (p.y() - eyeCentre[m.eye[size_t(i)]].y()) /
                                                             (kEyeRadius + 0.001f))));
            const float t = smoothstep(-1.05f, 0.0f, e);
            set(3, i, t * Vec3(0.0f, 0.0006f, 0.0f));
        }
        // 4: lip press. The vermilion rolls in: lips thin towards the slit and move back.
        if (skin && front > 0.0f && ax < kMouthHalf + 0.01f) {
            const float lat = bump(x / (kMouthHalf + 0.01f));
            const float dy = y - kMouthY;
            float v = 0.0f;
            if (dy > 0.0f || side > 0)
                v = -0.0022f * std::sin(kPi * clamp01(dy / 0.012f));
            else
                v = 0.0022f * std::sin(kPi * clamp01(-dy / 0.014f));
            set(4, i, lat * Vec3(0.0f, v, 0.0f));
            set(4, i, lat * gauss(dy, 0.008f) * Vec3(0.0f, 0.0f, -0.0025f));
        }
    }
    // 5..49: smaller smooth local deformations over the face, away from the eyes and the
    // mouth slit's sides (so that the lips never tear apart).
    {
        Rng rng(0x50524f5859ull);  // "PROXY"
        for (int k = 5; k < kExpressionDims; ++k) {
            const float amp = 0.0018f * (1.0f - 0.6f * float(k - 5) / 45.0f);
            const Vec3 c(float(rng.uniform(-0.05, 0.05)), float(rng.uniform(-0.11, 0.05)), 0.0f);
            const float sigma = float(rng.uniform(0.010, 0.022));
            Vec3 dir(float(rng.normal()), float(rng.normal()), float(rng.normal()));
            dir.normalize();
            const bool mirror = rng.bernoulli(0.5);
            for (int i = 0; i < n; ++i) {
                if (m.part[size_t(i)] != Part::Skin)
                    continue;
                const Vec3 p = m.pos[size_t(i)];
                const float front = smoothstep(0.02f, 0.06f, p.z());
                if (front <= 0.0f)
                    continue;
                const float eyeMask =
                    1.0f - gauss2(std::fabs(p.x()), p.y(), kEyeX, kEyeY, 0.018f, 0.014f);
                float w = gauss2(p.x(), p.y(), c.x(), c.y(), sigma, sigma);
                Vec3 d = dir;
                if (mirror) {
                    const float wm = gauss2(p.x(), p.y(), -c.x(), c.y(), sigma, sigma);
                    d = (w * dir + wm * Vec3(-dir.x(), dir.y(), dir.z())) / std::max(w + wm, 1e-6f);
                    w = std::max(w, wm);
                }
                set(k, i, amp * front * eyeMask * w * d);
            }
        }
    }

    // Landmarks (68, iBUG order).
    std::vector<std::vector<int>> vertexTriangles(static_cast<size_t>(n));
    for (Eigen::Index t = 0; t < m_triangles.rows(); ++t)
        for (int k = 0; k < 3; ++k)
            vertexTriangles[size_t(m_triangles(t, k))].push_back(int(t));
    auto atVertex = [&](int v) {
        SurfacePoint sp;
        const int t = vertexTriangles[size_t(v)].empty() ? 0 : vertexTriangles[size_t(v)][0];
        sp.triangle = t;
        for (int k = 0; k < 3; ++k)
            sp.weights[size_t(k)] = m_triangles(t, k) == v ? 1.0f : 0.0f;
        return sp;
    };
    // The frontmost skin vertex nearest (x, y) in the frontal projection; `sideFilter` limits
    // the search to one side of the mouth slit.
    auto nearestSkin = [&](float x, float y, int sideFilter) {
        int best = 0;
        float bestD = std::numeric_limits<float>::max();
        for (int i = 0; i < n; ++i) {
            if (m.part[size_t(i)] != Part::Skin || m.pos[size_t(i)].z() < 0.0f)
                continue;
            if (sideFilter != 0 && m.side[size_t(i)] != sideFilter)
                continue;
            const Vec3& p = m.pos[size_t(i)];
            const float d = (p.x() - x) * (p.x() - x) + (p.y() - y) * (p.y() - y) -
                            1e-4f * p.z();  // prefer the front surface on ties
            if (d < bestD) {
                bestD = d;
                best = i;
            }
        }
        return best;
    };
    m_landmarks.assign(size_t(kLandmarkCount), SurfacePoint{});
    // 0-16: jaw line, subject's right ear side to the left.
    for (int j = 0; j <= 16; ++j) {
        const float t = kPi * float(j) / 16.0f;                          // 0 .. pi
        const float ct = std::cos(t), st = std::max(0.0f, std::sin(t));  // sin(pi) < 0 in float
        const float x = -0.068f * (ct < 0 ? -1.0f : 1.0f) * std::pow(std::fabs(ct), 0.75f);
        const float y = 0.000f - (0.000f - kChinY) * std::pow(st, 1.4f);
        const float xs = x * (1.0f - 0.35f * std::pow(st, 4.0f));
        m_landmarks[size_t(j)] = atVertex(nearestSkin(xs, y, 0));
    }
    // 17-26: brows, image left to right.
    for (int j = 0; j < 5; ++j) {
        const float ax = 0.056f - 0.0105f * float(j);
        m_landmarks[size_t(17 + j)] = atVertex(nearestSkin(-ax, browCentreY(ax), 0));
        const float bx = 0.014f + 0.0105f * float(j);
        m_landmarks[size_t(22 + j)] = atVertex(nearestSkin(bx, browCentreY(bx), 0));
    }
    // 27-30: nose bridge to tip; 31-35 the nostril base.
    for (int j = 0; j < 4; ++j)
        m_landmarks[size_t(27 + j)] =
            atVertex(nearestSkin(0.0f, 0.006f + (kNoseTipY - 0.006f) * float(j) / 3.0f, 0));
    for (int j = 0; j < 5; ++j) {
        const float x = -0.013f + 0.0065f * float(j);
        const float y = -0.029f - 0.004f * (1.0f - std::fabs(x) / 0.013f);
        m_landmarks[size_t(31 + j)] = atVertex(nearestSkin(x, y, 0));
    }
    // 36-47: eyes, from the image-left corner across the upper lid and back along the lower.
    for (int e = 0; e < 2; ++e) {
        const int base = e == 0 ? 36 : 42;
        const std::vector<int>& um = lids[e].upperMarginIds;
        const std::vector<int>& lm = lids[e].lowerMarginIds;
        // The margin arrays span [-aMax, aMax]; the opening spans [-kLidAzimuth, kLidAzimuth].
        const int na = int(um.size()) - 1;
        const float aMax = kLidAzimuth + 0.35f;
        auto idx = [&](float a) {
            return std::max(0, std::min(na, int(std::lround((a + aMax) / (2 * aMax) * na))));
        };
        const float A = kLidAzimuth * 0.95f;
        m_landmarks[size_t(base + 0)] = atVertex(um[size_t(idx(-A))]);
        m_landmarks[size_t(base + 1)] = atVertex(um[size_t(idx(-A / 3))]);
        m_landmarks[size_t(base + 2)] = atVertex(um[size_t(idx(A / 3))]);
        m_landmarks[size_t(base + 3)] = atVertex(um[size_t(idx(A))]);
        m_landmarks[size_t(base + 4)] = atVertex(lm[size_t(idx(A / 3))]);
        m_landmarks[size_t(base + 5)] = atVertex(lm[size_t(idx(-A / 3))]);
    }
    // 48-59 outer lip, 60-67 inner lip.
    {
        const int rm = g.mouthRow;
        const int cr = g.id[size_t(rm * g.cols + g.mouthCornerCol[0])];
        const int cl = g.id[size_t(rm * g.cols + g.mouthCornerCol[1])];
        m_landmarks[48] = atVertex(cr);
        m_landmarks[54] = atVertex(cl);
        const float h = kMouthHalf;
        const std::array<float, 5> ux{-0.62f * h, -0.28f * h, 0.0f, 0.28f * h, 0.62f * h};
        for (int j = 0; j < 5; ++j)
            m_landmarks[size_t(49 + j)] =
                atVertex(nearestSkin(ux[size_t(j)], kMouthY + upperLipBorder(ux[size_t(j)]), 1));
        const std::array<float, 5> lx{0.62f * h, 0.28f * h, 0.0f, -0.28f * h, -0.62f * h};
        for (int j = 0; j < 5; ++j)
            m_landmarks[size_t(55 + j)] =
                atVertex(nearestSkin(lx[size_t(j)], kMouthY + lowerLipBorder(lx[size_t(j)]), -1));
        m_landmarks[60] = atVertex(cr);
        m_landmarks[64] = atVertex(cl);
        auto slit = [&](float x, bool lower) {
            int best = g.mouthCornerCol[0] + 1;
            for (int c = g.mouthCornerCol[0] + 1; c < g.mouthCornerCol[1]; ++c)
                if (std::fabs(m.pos[size_t(g.id[size_t(rm * g.cols + c)])].x() - x) <
                    std::fabs(m.pos[size_t(g.id[size_t(rm * g.cols + best)])].x() - x))
                    best = c;
            return lower ? g.lowerId[size_t(rm * g.cols + best)] : g.id[size_t(rm * g.cols + best)];
        };
        m_landmarks[61] = atVertex(slit(-0.5f * h, false));
        m_landmarks[62] = atVertex(slit(0.0f, false));
        m_landmarks[63] = atVertex(slit(0.5f * h, false));
        m_landmarks[65] = atVertex(slit(0.5f * h, true));
        m_landmarks[66] = atVertex(slit(0.0f, true));
        m_landmarks[67] = atVertex(slit(-0.5f * h, true));
    }
    buildLandmarkSubset();
}

Vertices ProxyHead::blendshape(int k) const {
    Vertices d(m_neutral.rows(), 3);
    if (k < 0 || k >= kExpressionDims)
        return Vertices::Zero(m_neutral.rows(), 3);
    for (Eigen::Index i = 0; i < m_neutral.rows(); ++i)
        d.row(i) = m_blendshapes.block<3, 1>(3 * i, k).transpose();
    return d;
}

void ProxyHead::pose(const float* frame, Vertices& out) const {
    posePoints(frame, m_neutral, m_blendshapes, m_jawWeight, m_headWeight, out);
}

std::string ProxyHead::expressionName(int k) const {
    static const char* const kNames[] = {"mouthOpen", "smile", "browRaise", "blink", "lipPress"};
    return k >= 0 && k < 5 ? kNames[k] : FaceModel::expressionName(k);
}

FaceSkeleton ProxyHead::skeleton() const {
    // p' = (1-wh)(1-wj) p + (1-wh) wj Tj(p) + wh (1-wj) Th(p) + wh wj Th(Tj(p)): posePoints
    // written as four-joint skinning.
    FaceSkeleton s;
    s.joints = {{"root", -1, Eigen::Vector3f::Zero(), JointDrive::None},
                {"head", 0, m_neckPivot, JointDrive::Head},
                {"jaw", 1, m_jawJoint, JointDrive::Jaw},
                {"jaw_below_head", 0, m_jawJoint, JointDrive::Jaw}};
    const Eigen::Index n = m_neutral.rows();
    s.influenceJoints.resize(n, 4);
    s.influenceWeights.resize(n, 4);
    for (Eigen::Index i = 0; i < n; ++i) {
        const float wj = m_jawWeight(i), wh = m_headWeight(i);
        s.influenceJoints.row(i) << 0, 1, 2, 3;
        s.influenceWeights.row(i) << (1 - wh) * (1 - wj), wh * (1 - wj), wh * wj, (1 - wh) * wj;
    }
    return s;
}

void ProxyHead::posePoints(const float* frame, const Vertices& neutral,
                           const Eigen::MatrixXf& shapes, const Eigen::VectorXf& jawWeight,
                           const Eigen::VectorXf& headWeight, Vertices& out) const {
    const Eigen::Index n = neutral.rows();
    out = neutral;
    // Expression: out += sum_k e_k B_k, skipping zero coefficients.
    Eigen::Map<Eigen::VectorXf> flat(out.data(), 3 * n);
    for (int k = 0; k < kExpressionDims; ++k)
        if (frame[k] != 0.0f)
            flat += frame[k] * shapes.col(k);
    // Jaw, then head (the jaw is a child of the head): LBS with weights split between them.
    const Eigen::Matrix3f rj = axisAngleToMatrix(frame + kJawOffset);
    const Eigen::Matrix3f rh = axisAngleToMatrix(frame + kRotationOffset);
    const bool jaw = !rj.isIdentity(0.0f);
    const bool head = !rh.isIdentity(0.0f);
    for (Eigen::Index i = 0; i < n; ++i) {
        Vec3 p = out.row(i).transpose();
        const float wj = jawWeight(i);
        if (jaw && wj > 0.0f)
            p += wj * (rj * (p - m_jawJoint) + m_jawJoint - p);
        const float wh = headWeight(i);
        if (head && wh > 0.0f)
            p += wh * (rh * (p - m_neckPivot) + m_neckPivot - p);
        out.row(i) = p.transpose();
    }
}

void ProxyHead::buildLandmarkSubset() {
    std::vector<int> local(size_t(m_neutral.rows()), -1);
    for (const SurfacePoint& sp : m_landmarks) {
        SurfacePoint mapped = sp;
        mapped.triangle = int(m_landmarkTriangles.rows());
        m_landmarkTriangles.conservativeResize(m_landmarkTriangles.rows() + 1, 3);
        for (int c = 0; c < 3; ++c) {
            const int v = m_triangles(sp.triangle, c);
            if (local[size_t(v)] < 0) {
                local[size_t(v)] = int(m_landmarkVertexIds.size());
                m_landmarkVertexIds.push_back(v);
            }
            m_landmarkTriangles(mapped.triangle, c) = local[size_t(v)];
        }
        m_landmarkPoints.push_back(mapped);
    }
    const Eigen::Index n = Eigen::Index(m_landmarkVertexIds.size());
    m_landmarkNeutral.resize(n, 3);
    m_landmarkBlendshapes.resize(3 * n, m_blendshapes.cols());
    m_landmarkJawWeight.resize(n);
    m_landmarkHeadWeight.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        const int v = m_landmarkVertexIds[size_t(i)];
        m_landmarkNeutral.row(i) = m_neutral.row(v);
        for (int c = 0; c < 3; ++c)
            m_landmarkBlendshapes.row(3 * i + c) = m_blendshapes.row(3 * v + c);
        m_landmarkJawWeight(i) = m_jawWeight(v);
        m_landmarkHeadWeight(i) = m_headWeight(v);
    }
}

Vertices ProxyHead::poseLandmarks(const float* frame) const {
    Vertices posed;
    posePoints(frame, m_landmarkNeutral, m_landmarkBlendshapes, m_landmarkJawWeight,
               m_landmarkHeadWeight, posed);
    return surfacePositions(posed, m_landmarkTriangles, m_landmarkPoints);
}

}  // namespace ls
