#pragma once

// Meshes for the MeshView tests and bench: the built-in ProxyHead when core/face is built
// (LS_HAVE_PROXYHEAD), else a generated head-sized UV sphere.

#include <cmath>
#include <string>

#include <Eigen/Core>

#include "core/face/facemodel.h"
#ifdef LS_HAVE_PROXYHEAD
#include "core/face/proxyhead.h"
#endif

namespace ls::test {

struct TestMesh {
    std::string name;  // "proxy" or "sphere"
    Triangles triangles;
    VertexColors colors;
    Vertices neutral;
};

// A UV sphere of radius 0.1 m: (rings + 1) x segments vertices; 70 x 72 gives 5112.
inline TestMesh uvSphere(int rings = 70, int segments = 72) {
    TestMesh m;
    m.name = "sphere";
    const int n = (rings + 1) * segments;
    m.neutral.resize(n, 3);
    m.colors.resize(n, 3);
    for (int r = 0; r <= rings; ++r) {
        const double theta = M_PI * r / rings;
        for (int s = 0; s < segments; ++s) {
            const double phi = 2 * M_PI * s / segments;
            const int i = r * segments + s;
            m.neutral.row(i) << float(0.09 * std::sin(theta) * std::sin(phi)),
                float(0.11 * std::cos(theta)), float(0.1 * std::sin(theta) * std::cos(phi));
            m.colors.row(i) << 0.86f, 0.70f - 0.1f * float(r) / rings, 0.60f;
        }
    }
    m.triangles.resize(2 * rings * segments, 3);
    int t = 0;
    for (int r = 0; r < rings; ++r) {
        for (int s = 0; s < segments; ++s) {
            const int a = r * segments + s, b = r * segments + (s + 1) % segments;
            const int c = a + segments, d = b + segments;
            m.triangles.row(t++) << a, c, b;
            m.triangles.row(t++) << b, c, d;
        }
    }
    return m;
}

// The sphere "posed": a bulge travelling round it with `phase` (radians).
inline Vertices posedSphere(const TestMesh& m, double phase) {
    Vertices v = m.neutral;
    for (Eigen::Index i = 0; i < v.rows(); ++i) {
        const double bump =
            1.0 + 0.15 * std::max(0.0, std::cos(3.0 * std::atan2(v(i, 0), v(i, 2)) - phase));
        v.row(i) *= float(bump);
    }
    return v;
}

#ifdef LS_HAVE_PROXYHEAD
inline const ProxyHead& proxyHead() {
    static const ProxyHead head;
    return head;
}
#endif

inline TestMesh testMesh() {
#ifdef LS_HAVE_PROXYHEAD
    const ProxyHead& head = proxyHead();
    return TestMesh{"proxy", head.triangles(), head.vertexColors(), head.neutral()};
#else
    return uvSphere();
#endif
}

// A clearly different pose: head turned and tilted, mouth open (or the sphere's bulge).
inline Vertices posedTestMesh(const TestMesh& m, double t) {
#ifdef LS_HAVE_PROXYHEAD
    float frame[56] = {};
    frame[0] = float(0.8 * std::sin(t));          // mouth open
    frame[1] = float(0.6 * std::cos(0.7 * t));    // smile
    frame[50] = float(0.25 * std::sin(0.9 * t));  // pitch
    frame[51] = float(0.45 * std::sin(0.5 * t));  // yaw
    frame[53] = float(0.15 * (1 + std::sin(t)));  // jaw
    Vertices out;
    proxyHead().pose(frame, out);
    return out;
#else
    return posedSphere(m, t);
#endif
}

}  // namespace ls::test
