// listener-studio: the desktop studio.
#include <QApplication>
#include <QCommandLineParser>
#include <QTimer>

#include "app/studio/mainwindow.h"
#include "app/studio/studiostyle.h"

int main(int argc, char** argv) {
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
    parser.addPositionalArgument(QStringLiteral("clip"),
                                 QStringLiteral("Speaker clip to open (optional)"));
    const QCommandLineOption screenshot(
        QStringLiteral("screenshot"),
        QStringLiteral("Save a PNG of the window once it is shown, then quit (docs, tests)."),
        QStringLiteral("png"));
    parser.addOption(screenshot);
    parser.process(app);

    ls::studio::MainWindow window;
    window.show();
    if (!parser.positionalArguments().isEmpty())
        window.openClip(parser.positionalArguments().first());
    if (parser.isSet(screenshot)) {
        const QString path = parser.value(screenshot);
        QTimer::singleShot(500, &window, [&window, path]() {
            const bool saved = window.grab().save(path);
            QApplication::exit(saved ? 0 : 1);
        });
    }
    return app.exec();
}
