// bench_meshview [--seconds S] [--size WxH]: the MeshView's paint rate while a ~5000-vertex
// mesh (ProxyHead when built, else a UV sphere) is re-posed every frame. Needs an X display
// (xvfb-run). --sphere uses a 5112-vertex UV sphere instead. --window WxH puts the view in the
// top-left corner of a larger top-level window (as in the studio), which Qt then composites
// through GL for every 3D frame: the difference is that composition's cost. Prints figures;
// asserts nothing.

#include <QApplication>
#include <QElapsedTimer>
#include <QWidget>

#include <algorithm>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "tests/mesh/meshtestutil.h"
#include "widgets/mesh/meshview.h"

int main(int argc, char** argv) {
    qputenv("QT_QPA_PLATFORM",
            qgetenv("QT_QPA_PLATFORM").isEmpty() ? "xcb" : qgetenv("QT_QPA_PLATFORM"));
    qputenv("QT_XCB_GL_INTEGRATION", "xcb_glx");
    double seconds = 3.0;
    int width = 800, height = 600;
    bool sphere = false;
    int windowWidth = 0, windowHeight = 0;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--seconds") && i + 1 < argc) {
            seconds = std::atof(argv[++i]);
        } else if (!std::strcmp(argv[i], "--size") && i + 1 < argc) {
            if (std::sscanf(argv[++i], "%dx%d", &width, &height) != 2) {
                std::fprintf(stderr, "bench_meshview: --size expects WxH\n");
                return 2;
            }
        } else if (!std::strcmp(argv[i], "--window") && i + 1 < argc) {
            if (std::sscanf(argv[++i], "%dx%d", &windowWidth, &windowHeight) != 2) {
                std::fprintf(stderr, "bench_meshview: --window expects WxH\n");
                return 2;
            }
        } else if (!std::strcmp(argv[i], "--sphere")) {
            sphere = true;
        } else {
            std::fprintf(
                stderr,
                "usage: bench_meshview [--seconds S] [--size WxH] [--window WxH] [--sphere]\n");
            return 2;
        }
    }
    QApplication app(argc, argv);
    QWidget window;
    ls::widgets::MeshView view(windowWidth > 0 ? &window : nullptr);
    view.resize(width, height);
    if (windowWidth > 0) {
        window.resize(std::max(windowWidth, width), std::max(windowHeight, height));
        window.show();
    } else {
        view.show();
    }
    const ls::test::TestMesh mesh = sphere ? ls::test::uvSphere() : ls::test::testMesh();
    view.setMesh(mesh.triangles, mesh.colors, mesh.neutral);
    view.setOverlayText("token 17  p 0.42");
    // Warm up (first paints compile shaders).
    for (int i = 0; i < 10; ++i) {
        view.setVertices(sphere ? ls::test::posedSphere(mesh, 0.1 * i)
                                : ls::test::posedTestMesh(mesh, 0.1 * i));
        view.requestRender();
        app.processEvents();
    }
    QElapsedTimer timer;
    timer.start();
    const int64_t painted0 = view.paintedFrames();
    int64_t updates = 0;
    double poseMs = 0;
    while (timer.elapsed() < qint64(seconds * 1000)) {
        QElapsedTimer poseTimer;
        poseTimer.start();
        const double phase = 0.05 * double(updates);
        const ls::Vertices v =
            sphere ? ls::test::posedSphere(mesh, phase) : ls::test::posedTestMesh(mesh, phase);
        poseMs += poseTimer.nsecsElapsed() / 1e6;
        view.setVertices(v);
        ++updates;
        // Wait for this update to be painted before posing the next (one paint per pose).
        const int64_t before = view.paintedFrames();
        while (view.paintedFrames() == before && timer.elapsed() < qint64(seconds * 1000) + 1000)
            app.processEvents(QEventLoop::AllEvents, 5);
    }
    const double wall = timer.elapsed() / 1000.0;
    const int64_t painted = view.paintedFrames() - painted0;
    std::printf(
        "meshview %dx%d%s, %s mesh of %d vertices re-posed every frame: %.1f fps "
        "(%lld frames painted in %.2f s; MeshView::measuredFps %.1f; posing %.2f ms/frame)\n",
        width, height,
        windowWidth > 0 ? (" in a " + std::to_string(windowWidth) + "x" +
                           std::to_string(windowHeight) + " window")
                              .c_str()
                        : "",
        mesh.name.c_str(), view.vertexCount(), double(painted) / wall, (long long)painted, wall,
        view.measuredFps(), poseMs / double(std::max<int64_t>(1, updates)));
    return 0;
}
