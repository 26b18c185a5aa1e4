// The studio window end to end: open a clip, play, edit with the keys, undo/redo, export.
#include <QAction>
#include <QMenuBar>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "app/studio/mainwindow.h"
#include "app/studio/playback.h"
#include "app/studio/studiodocument.h"
#include "app/studio/studiostyle.h"
#include "app/studio/takespanel.h"
#include "core/audio/audiobuffer.h"
#include "core/motion/flamejson.h"
#include "widgets/common/timeaxis.h"
#include "widgets/mesh/meshview.h"

using namespace ls;
using ls::studio::MainWindow;

namespace {

// The demo clip when it is there, else a generated one (speech-like audio + a nodding speaker).
QString clipPath(const QTemporaryDir& dir) {
    const QString demo = QStringLiteral(LS_SOURCE_DIR "/resources/demo/speaker.mp4");
    if (QFileInfo::exists(demo))
        return demo;
    AudioBuffer audio;
    const int n = 10 * audio.sampleRate;
    audio.samples.resize(size_t(n));
    for (int i = 0; i < n; ++i) {
        const double t = double(i) / audio.sampleRate;
        const double env = std::fmod(t, 1.5) < 1.0 ? std::pow(std::sin(M_PI * t * 4), 2) : 0;
        audio.samples[size_t(i)] = float(0.3 * env * std::sin(2 * M_PI * 140 * t));
    }
    const QString wav = dir.path() + "/clip.wav";
    writeWav(wav.toStdString(), audio);
    MotionSequence motion(300);
    for (int t = 0; t < motion.frames(); ++t)
        motion.data()(t, kRotationOffset) = float(0.1 * std::sin(t * 0.2));
    writeFlameJson((dir.path() + "/speaker.json").toStdString(), FlameSequence{motion, "{}"});
    return wav;
}

// LS_SCREENSHOT_DIR=docs/images writes the README's screenshots from this test.
void screenshot(QWidget& w, const char* name) {
    const QString dir = QString::fromLocal8Bit(qgetenv("LS_SCREENSHOT_DIR"));
    if (dir.isEmpty())
        return;
    QTest::qWait(300);
    w.grab().save(dir + "/" + name);
}

void press(QWidget* w, Qt::Key key, Qt::KeyboardModifiers mods = Qt::NoModifier) {
    QTest::keyClick(w, key, mods);
}

}  // namespace

class TestMainWindow : public QObject {
    Q_OBJECT
private Q_SLOTS:
    void initTestCase() {
        qputenv("LS_NO_RECOVERY_PROMPT", "1");
        ls::studio::applyStudioStyle(*qApp);
        qputenv("LS_RECOVERY_DIR", qgetenv("LS_TEST_TMP") + "/recovery-mainwindow");
    }

    void hasTheMenus() {
        MainWindow w;
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        QStringList menus;
        for (QAction* a : w.menuBar()->actions())
            menus << a->text();
        QCOMPARE(menus, (QStringList{"&File", "&Edit", "&Generate", "&View", "&Help"}));
        QCOMPARE(w.windowTitle(), QStringLiteral("Listener Studio"));
    }

    void refusesAFileThatIsNotMediaNamingIt() {
        const QString dir = QString::fromLocal8Bit(qgetenv("LS_TEST_TMP"));
        std::filesystem::create_directories(dir.toStdString());
        const QString path = dir + "/not-media.mp4";
        std::ofstream(path.toStdString()) << "this is not a video";
        MainWindow w;
        QVERIFY(!w.openClip(path, true));
        QVERIFY2(w.lastError().contains("not-media.mp4"), qPrintable(w.lastError()));
        QCOMPARE(w.windowTitle(), QStringLiteral("Listener Studio"));
    }

    void opensPlaysEditsUndoesAndExports() {
        QTemporaryDir dir;
        MainWindow w;
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        // Window shortcuts need the window active (Xvfb has no window manager to do it).
        w.activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(&w));
        QVERIFY(w.openClip(clipPath(dir), true));
        w.waitUntilIdle();
        QVERIFY2(w.document()->hasSession(), qPrintable(w.lastError()));
        Session* s = w.document()->session();
        QVERIFY(s->generated());

        // Play for a moment: the playhead moves.
        press(&w, Qt::Key_Space);
        QVERIFY(w.playback()->isPlaying());
        QTRY_VERIFY_WITH_TIMEOUT(w.playback()->frame() > 3, 5000);
        press(&w, Qt::Key_Space);
        QVERIFY(!w.playback()->isPlaying());

        // Resample window 3 (R) until its code changes, pin window 4 (P).
        const auto before = s->tokens();
        w.selectWindows({3});
        for (int i = 0; i < 20 && s->tokens()[3].code == before[3].code; ++i)
            press(&w, Qt::Key_R);
        QVERIFY(s->tokens()[3].code != before[3].code);
        w.selectWindows({4});
        press(&w, Qt::Key_P);
        QVERIFY(s->tokens()[4].pinned);
        QVERIFY(w.windowTitle().contains("*"));
        const auto edited = s->tokens();

        // Undo everything, redo everything.
        QUndoStack* undo = w.document()->undoStack();
        while (undo->canUndo())
            press(&w, Qt::Key_Z, Qt::ControlModifier);
        QCOMPARE(s->tokens()[3].code, before[3].code);
        QVERIFY(!s->tokens()[4].pinned);
        QVERIFY(!w.windowTitle().contains("*"));
        while (undo->canRedo())
            press(&w, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
        QCOMPARE(s->tokens()[3].code, edited[3].code);
        QVERIFY(s->tokens()[4].pinned);
        w.selectWindows({3, 4});
        w.playback()->seek(3 * 8 + 4);
        w.timeAxis()->setVisibleRange(0, 300);
        screenshot(w, "studio-edit.png");

        // Takes for window 5: choosing one commits it, pinned.
        w.openTakes(5);
        QCOMPARE(w.takesPanel()->window(), 5);
        QVERIFY(!w.takesPanel()->takes().empty());
        screenshot(w, "studio-takes.png");
        const int pick = std::min<int>(1, int(w.takesPanel()->takes().size()) - 1);
        const int code = w.takesPanel()->takes()[size_t(pick)].code;
        press(&w, Qt::Key(Qt::Key_1 + pick));
        QCOMPARE(s->tokens()[5].code, code);
        QVERIFY(s->tokens()[5].pinned);

        // Export FLAME JSON and read it back.
        const QString out = dir.path() + "/listener.json";
        QVERIFY(w.document()->exportFlameJson(out).ok());
        auto back = readFlameJson(out.toStdString());
        QVERIFY(back.ok());
        QCOMPARE(back->motion.frames(), s->frameCount());
        QVERIFY(back->motion.data() == s->motion().data());
        QVERIFY(back->provenanceJson.find("\"pins\":[4,5]") != std::string::npos);
    }

    void crashRecoveryOffersTheAutosave() {
        QTemporaryDir dir;
        const QString recovery = dir.path() + "/recovery";
        qputenv("LS_RECOVERY_DIR", recovery.toLocal8Bit());
        QString autosavePath;
        {
            MainWindow w;
            QVERIFY(w.openClip(clipPath(dir), true));
            w.waitUntilIdle();
            w.selectWindows({2});
            w.document()->setToken(2, 9);
            // What the 30 s autosave timer writes; then the studio "crashes" (no close event).
            autosavePath = recovery + "/crashed.lsproj";
            QVERIFY(w.document()->writeAutosave(autosavePath).ok());
        }
        QVERIFY(QFileInfo::exists(autosavePath));
        MainWindow next;
        ls::studio::StudioDocument* doc = next.document();
        doc->openProject(autosavePath, {}, true);
        next.waitUntilIdle();
        QVERIFY(doc->hasSession());
        QCOMPARE(doc->session()->tokens()[2].code, 9);
        QVERIFY(doc->isModified());
        qputenv("LS_RECOVERY_DIR", qgetenv("LS_TEST_TMP") + "/recovery-mainwindow");
    }
};

QTEST_MAIN(TestMainWindow)
#include "tst_mainwindow.moc"
