// listener-studio: the desktop studio.
#include <cstdio>
#include <functional>
#include <memory>
#include <utility>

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

// Resident and peak resident memory of this process, MB (Linux).
std::pair<long, long> residentMb() {
    long rss = 0, hwm = 0;
    if (FILE* f = std::fopen("/proc/self/status", "r")) {
        char line[256];
        while (std::fgets(line, sizeof line, f)) {
            std::sscanf(line, "VmRSS: %ld", &rss);
            std::sscanf(line, "VmHWM: %ld", &hwm);
        }
        std::fclose(f);
    }
    return {rss / 1024, hwm / 1024};
}

// Runs `next` once the whole clip is generated (a long clip's rest generates after it opens).
void whenGenerated(ls::studio::StudioDocument* doc, QObject* context, std::function<void()> next) {
    if (!doc->generationPending() && !doc->isBusy()) {
        next();
        return;
    }
    auto connection = std::make_shared<QMetaObject::Connection>();
    *connection = QObject::connect(doc, &ls::studio::StudioDocument::generationPendingChanged,
                                   context, [connection, next](bool pending) {
                                       if (pending)
                                           return;
                                       QObject::disconnect(*connection);
                                       next();
                                   });
}

// --benchmark: time to playable, the 3D view's frame rate while a long clip's rest generates
// and afterwards, memory, and the longest GUI stall while the whole clip generates again.
// Prints one line per figure and quits (non-zero when opening or generating fails).
void runBenchmark(ls::studio::MainWindow& window, const QElapsedTimer& launch) {
    auto* doc = window.document();
    auto first = std::make_shared<bool>(true);
    auto measureFps = [&window](int ms, std::function<void()> next) {
        QTimer::singleShot(ms, &window, [&window, next]() {
            const QSize size = window.meshView()->size();
            std::printf("%.1f fps at %dx%d", window.meshView()->measuredFps(), size.width(),
                        size.height());
            next();
        });
    };
    // Opening failed (the error went to the status bar, not a dialog): say so and quit.
    QObject::connect(doc, &ls::studio::StudioDocument::busyChanged, &window,
                     [=, &window](bool busy) {
                         if (busy || !*first)
                             return;
                         QTimer::singleShot(0, &window, [=, &window]() {
                             if (*first && !doc->isBusy() && !doc->hasSession()) {
                                 std::printf("benchmark: the clip did not open: %s\n",
                                             window.lastError().toUtf8().constData());
                                 std::fflush(stdout);
                                 QApplication::exit(1);
                             }
                         });
                     });
    QObject::connect(
        doc, &ls::studio::StudioDocument::sessionReplaced, &window, [=, &window, &launch]() {
            if (!*first)
                return;
            *first = false;
            const auto [rss, peak] = residentMb();
            std::printf("launch to playable: %.2f s (%d frames; resident %ld MB, peak %ld MB)\n",
                        launch.nsecsElapsed() * 1e-9, doc->session()->frameCount(), rss, peak);
            std::fflush(stdout);
            window.playback()->play();
            const bool pending = doc->generationPending();
            auto afterRest = [=, &window, &launch]() {
                if (pending) {
                    const auto [rss2, peak2] = residentMb();
                    std::printf(
                        "whole clip generated: %.2f s after launch (resident %ld MB, peak %ld "
                        "MB)\n",
                        launch.nsecsElapsed() * 1e-9, rss2, peak2);
                }
                // Steady state: the Codebook atlas (built in the background after opening) done.
                window.atlasBuilder()->wait();
                std::printf("codebook atlas ready: %.2f s after launch\n",
                            launch.nsecsElapsed() * 1e-9);
                std::printf("3D view while playing: ");
                measureFps(4000, [=, &window]() {
                    std::printf(" (default layout)\n3D view while playing: ");
                    // The reference size: the 3D view at 800 x 600.
                    window.meshView()->setFixedSize(800, 600);
                    measureFps(4000, [=, &window]() {
                        std::printf("\n");
                        std::fflush(stdout);
                        window.meshView()->setMinimumSize(320, 240);
                        window.meshView()->setMaximumSize(QWIDGETSIZE_MAX, QWIDGETSIZE_MAX);
                        window.playback()->pause();
                        // After the layout settled: generate the whole clip again on the worker.
                        QTimer::singleShot(500, &window, [=, &window]() {
                            window.resetStallMeter();
                            auto gen = std::make_shared<QElapsedTimer>();
                            gen->start();
                            doc->regenerate(
                                doc->session()->seed() + 1, [=, &window](const ls::Status& s) {
                                    whenGenerated(doc, &window, [=, &window]() {
                                        const auto [rss3, peak3] = residentMb();
                                        std::printf(
                                            "whole-clip generation: %.2f s (%s), longest "
                                            "GUI-thread stall %.0f ms; resident %ld MB, peak "
                                            "%ld MB\n",
                                            gen->nsecsElapsed() * 1e-9, s.ok() ? "ok" : "failed",
                                            window.longestStallMs(), rss3, peak3);
                                        std::fflush(stdout);
                                        QApplication::exit(s.ok() ? 0 : 1);
                                    });
                                });
                        });
                    });
                });
            };
            if (!pending) {
                afterRest();
                return;
            }
            std::printf("3D view while the rest generates: ");
            measureFps(2000, [=, &window]() {
                std::printf("\n");
                std::fflush(stdout);
                whenGenerated(doc, &window, afterRest);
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
        window.openClip(parser.positionalArguments().first(),
                        parser.isSet(screenshot) || parser.isSet(benchmark));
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
