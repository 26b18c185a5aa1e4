// listener-studio: the desktop studio.
#include <cstdio>

#include <QApplication>
#include <QCommandLineParser>
#include <QElapsedTimer>
#include <QTimer>

#include "app/studio/codebookatlas.h"
#include "app/studio/mainwindow.h"
#include "app/studio/playback.h"
#include "app/studio/studiodocument.h"
#include "app/studio/studiostyle.h"
#include "core/base/memorytuning.h"
#include "widgets/mesh/meshview.h"

namespace {

// --benchmark: time to playable, 3D view fps while playing, longest GUI stall while a whole
// clip generates on the worker. Prints one line per figure and quits.
void runBenchmark(ls::studio::MainWindow& window, const QElapsedTimer& launch) {
    auto* doc = window.document();
    auto report = std::make_shared<QString>();
    QObject::connect(
        doc, &ls::studio::StudioDocument::sessionReplaced, &window, [&window, doc, &launch]() {
            static bool first = true;
            if (!first)
                return;
            first = false;
            std::printf("launch to playable: %.2f s\n", launch.nsecsElapsed() * 1e-9);
            // Steady state: the Codebook atlas (built in the background after opening) done.
            window.atlasBuilder()->wait();
            std::printf("codebook atlas ready: %.2f s after launch\n",
                        launch.nsecsElapsed() * 1e-9);
            std::fflush(stdout);
            window.playback()->play();
            QTimer::singleShot(4000, &window, [&window, doc]() {
                const QSize size = window.meshView()->size();
                std::printf("3D view while playing: %.1f fps at %dx%d (default layout)\n",
                            window.meshView()->measuredFps(), size.width(), size.height());
                std::fflush(stdout);
                // The reference size: the 3D view at 800 x 600.
                window.meshView()->setFixedSize(800, 600);
            });
            QTimer::singleShot(8000, &window, [&window, doc]() {
                const QSize size = window.meshView()->size();
                std::printf("3D view while playing: %.1f fps at %dx%d\n",
                            window.meshView()->measuredFps(), size.width(), size.height());
                window.meshView()->setMinimumSize(320, 240);
                window.meshView()->setMaximumSize(QWIDGETSIZE_MAX, QWIDGETSIZE_MAX);
                window.playback()->pause();
            });
            // After the layout settled: generate the whole clip again on the worker.
            QTimer::singleShot(8500, &window, [&window, doc]() {
                window.resetStallMeter();
                QElapsedTimer gen;
                gen.start();
                doc->open(doc->session()->clip().sources, window.modelPath(),
                          doc->session()->seed() + 1, [&window, gen](const ls::Status& s) {
                              std::printf(
                                  "whole-clip generation: %.2f s (%s), longest GUI-thread "
                                  "stall %.0f ms\n",
                                  gen.nsecsElapsed() * 1e-9, s.ok() ? "ok" : "failed",
                                  window.longestStallMs());
                              std::fflush(stdout);
                              QApplication::exit(s.ok() ? 0 : 1);
                          });
            });
        });
}

}  // namespace

int main(int argc, char** argv) {
    QElapsedTimer launch;
    launch.start();
    ls::tuneAllocator();  // before the first large allocation
    // Debian's VTK is GLX-only: the 3D view needs an xcb/GLX context (STACK.md, pitfall 2).
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "xcb");
    if (qEnvironmentVariableIsEmpty("QT_XCB_GL_INTEGRATION"))
        qputenv("QT_XCB_GL_INTEGRATION", "xcb_glx");
    QApplication app(argc, argv);
    QApplication::setApplicationName(QStringLiteral("Listener Studio"));
    QApplication::setOrganizationName(QStringLiteral("Listener Studio"));
    QApplication::setApplicationVersion(QStringLiteral("0.1.0"));
    ls::studio::applyStudioStyle(app);

    QCommandLineParser parser;
    parser.setApplicationDescription(
        QStringLiteral("Listener Studio: generate and curate listener motion"));
    parser.addHelpOption();
    parser.addVersionOption();
    parser.addPositionalArgument(
        QStringLiteral("clip"),
        QStringLiteral("Speaker clip (video or audio; speaker.json / listener.json beside it are "
                       "picked up) or a project (.lsproj) to open"));
    const QCommandLineOption model(
        QStringLiteral("model"), QStringLiteral("Model bundle to use (default: models/studio.lsm)"),
        QStringLiteral("lsm"));
    const QCommandLineOption screenshot(
        QStringLiteral("screenshot"),
        QStringLiteral(
            "Save a PNG of the window once the clip is loaded, then quit (docs, tests)."),
        QStringLiteral("png"));
    const QCommandLineOption benchmark(
        QStringLiteral("benchmark"),
        QStringLiteral("Print launch-to-playable time, 3D view fps while playing and the longest "
                       "GUI stall during a whole-clip generation, then quit."));
    parser.addOption(model);
    parser.addOption(screenshot);
    parser.addOption(benchmark);
    parser.process(app);

    ls::studio::MainWindow window;
    if (parser.isSet(model))
        window.setModelPath(parser.value(model));
    window.show();
    if (parser.isSet(benchmark))
        runBenchmark(window, launch);
    if (!parser.positionalArguments().isEmpty())
        window.openClip(parser.positionalArguments().first(), parser.isSet(screenshot));
    if (parser.isSet(screenshot)) {
        const QString path = parser.value(screenshot);
        QTimer::singleShot(300, &window, [&window, path]() {
            window.waitUntilIdle();
            window.atlasBuilder()->wait();
            QTimer::singleShot(700, &window, [&window, path]() {
                const bool saved = window.screenshot().save(path);
                QApplication::exit(saved ? 0 : 1);
            });
        });
    }
    return app.exec();
}
