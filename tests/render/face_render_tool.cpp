// Writes the proxy head renders and prints the render speed.
//   face_render_tool <repo root>          docs/images/face-*.png (512) and
//                                         tests/render/baselines/face-*.png (256)
//   face_render_tool --sweep <dir> <n> [s] n frames of a seeded talking-head-like motion with
//                                         small head rotations (times s) and expressions
//                                         (512), for checking a face detector on them
//   face_render_tool --pose <png> c=v ... one 512 render with motion column c set to v
//   face_render_tool --time [size]        the speed figures only (default 512)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include "core/base/rng.h"
#include "core/face/proxyhead.h"
#include "core/plot/png.h"
#include "core/render/facerenderer.h"
#include "tests/render/renderposes.h"

namespace {

std::unique_ptr<ls::FaceRenderer> makeRenderer(const ls::FaceModel& face, int size) {
    ls::RenderSettings s;
    s.width = size;
    s.height = size;
    auto r = ls::FaceRenderer::create(face, s);
    if (!r.ok()) {
        std::fprintf(stderr, "%s\n", r.error().describe().c_str());
        return nullptr;
    }
    return std::move(r).value();
}

bool renderTo(ls::FaceRenderer& r, const std::vector<float>& frame, const std::string& path) {
    auto image = r.renderFrame(frame.data());
    if (!image.ok()) {
        std::fprintf(stderr, "%s\n", image.error().describe().c_str());
        return false;
    }
    auto st = ls::writePng(path, *image);
    if (!st.ok()) {
        std::fprintf(stderr, "%s\n", st.error().describe().c_str());
        return false;
    }
    return true;
}

// A seeded motion: speech-like mouth, smiles, brow raises, blinks, small head rotations.
std::vector<float> sweepFrame(ls::Rng& rng, int t, double rotationScale = 1.0) {
    std::vector<float> f(ls::kMotionDims, 0.0f);
    const double s = t / 30.0;
    const float open =
        float(std::max(0.0, std::sin(2 * M_PI * 3.1 * s))) * float(rng.uniform(0.3, 1.0));
    f[0] = 1.2f * open;
    f[ls::kJawOffset] = 0.2f * open;
    f[1] = float(0.9 * std::max(0.0, std::sin(2 * M_PI * 0.13 * s)) + rng.uniform(-0.1, 0.1));
    f[2] = float(0.8 * std::max(0.0, std::sin(2 * M_PI * 0.21 * s + 1.0)));
    f[3] = rng.bernoulli(0.08) ? 1.5f : 0.0f;
    f[4] = float(0.5 * std::max(0.0, std::sin(2 * M_PI * 0.17 * s + 2.0)));
    for (int k = 5; k < ls::kExpressionDims; ++k)
        f[size_t(k)] = float(rng.uniform(-1.0, 1.0));
    ls::EulerAngles e;
    e.pitch = 0.15 * std::sin(2 * M_PI * 0.4 * s) + rng.uniform(-0.03, 0.03);
    e.yaw = 0.15 * std::sin(2 * M_PI * 0.23 * s + 0.5);
    e.roll = 0.08 * std::sin(2 * M_PI * 0.31 * s + 1.5);
    e.pitch *= rotationScale;
    e.yaw *= rotationScale;
    e.roll *= rotationScale;
    const Eigen::Vector3f aa = ls::eulerToAxisAngle(e);
    for (int k = 0; k < 3; ++k)
        f[size_t(ls::kRotationOffset + k)] = aa(k);
    return f;
}

}  // namespace

int main(int argc, char** argv) {
    const std::string first = argc > 1 ? argv[1] : ".";
    ls::ProxyHead head;
    std::printf("proxy head: %d vertices, %d triangles\n", head.vertexCount(),
                int(head.triangles().rows()));
    if (first == "--sweep") {
        if (argc < 4)
            return 2;
        const std::string dir = argv[2];
        const int n = std::atoi(argv[3]);
        const double scale = argc > 4 ? std::atof(argv[4]) : 1.0;
        auto r = makeRenderer(head, 512);
        if (!r)
            return 1;
        ls::Rng rng(11);
        for (int t = 0; t < n; ++t) {
            char name[64];
            std::snprintf(name, sizeof name, "/sweep-%04d.png", t);
            if (!renderTo(*r, sweepFrame(rng, t * 7, scale), dir + name))
                return 1;
        }
        return 0;
    }
    if (first == "--pose") {  // --pose <out.png> <column>=<value> ...
        if (argc < 3)
            return 2;
        std::vector<float> f(ls::kMotionDims, 0.0f);
        for (int i = 3; i < argc; ++i) {
            const std::string a = argv[i];
            const size_t eq = a.find('=');
            const int col = std::atoi(a.substr(0, eq).c_str());
            if (eq == std::string::npos || col < 0 || col >= ls::kMotionDims)
                return 2;
            f[size_t(col)] = float(std::atof(a.substr(eq + 1).c_str()));
        }
        auto r = makeRenderer(head, 512);
        return r && renderTo(*r, f, argv[2]) ? 0 : 1;
    }
    if (first != "--time") {
        auto docs = makeRenderer(head, 512);
        auto base = makeRenderer(head, 256);
        if (!docs || !base)
            return 1;
        for (const ls::test::NamedPose& p : ls::test::docPoses()) {
            if (!renderTo(*docs, p.frame, first + "/docs/images/face-" + p.name + ".png") ||
                !renderTo(*base, p.frame,
                          first + "/tests/render/baselines/face-" + p.name + ".png"))
                return 1;
        }
    }
    // Speed of posing alone, then at 512x512: pose + normals + render + read back.
    {
        ls::Rng rng(5);
        ls::Vertices v;
        const int n = 300;
        std::vector<std::vector<float>> frames;
        for (int t = 0; t < n; ++t)
            frames.push_back(sweepFrame(rng, t));
        auto p0 = std::chrono::steady_clock::now();
        for (int t = 0; t < n; ++t) {
            head.pose(frames[size_t(t)].data(), v);
            const ls::Vertices normals = ls::vertexNormals(v, head.triangles());
            (void)normals;
        }
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - p0).count();
        std::printf("pose + normals alone: %.2f ms per frame\n", 1000.0 * s / n);
    }
    const int size = first == "--time" && argc > 2 ? std::atoi(argv[2]) : 512;
    auto r = makeRenderer(head, size);
    if (!r)
        return 1;
    ls::Rng rng(5);
    const int frames = 120;
    auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    for (int t = 0; t < frames; ++t) {
        const std::vector<float> f = sweepFrame(rng, t);
        if (!r->renderFrame(f.data()).ok())
            return 1;
    }
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    std::printf(
        "render: %d frames at %dx%d (pose + render + read back) in %.2f s: %.1f fps; "
        "%.1f ms CPU per frame (all threads)\n",
        frames, size, size, sec, frames / sec, 1000.0 * cpu / frames);
    return 0;
}
