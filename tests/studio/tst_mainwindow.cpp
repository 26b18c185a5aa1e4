// The studio window end to end: open a clip, play, edit with the keys, undo/redo, export.
#include <QAction>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QDropEvent>
#include <QLineSeries>
#include <QMenuBar>
#include <QMimeData>
#include <QProcess>
#include <QScatterSeries>
#include <QSignalSpy>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTest>

#include <signal.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "app/studio/clipsources.h"
#include "app/studio/codebookatlas.h"
#include "app/studio/intensitydialog.h"
#include "app/studio/mainwindow.h"
#include "app/studio/playback.h"
#include "app/studio/steerdialog.h"
#include "app/studio/studiodocument.h"
#include "app/studio/studiostyle.h"
#include "app/studio/takespanel.h"
#include "core/audio/audiobuffer.h"
#include "core/base/fileio.h"
#include "core/base/json.h"
#include "core/base/npz.h"
#include "core/eval/cuemarks.h"
#include "core/face/proxyhead.h"
#include "core/media/mediainfo.h"
#include "core/metrics/synchrony.h"
#include "core/motion/flamejson.h"
#include "core/render/performancevideo.h"
#include "core/session/project.h"
#include "tests/flametestutil.h"
#include "tests/studio/studiotestutil.h"
#include "widgets/codebook/codebookdock.h"
#include "widgets/codebook/codebookentry.h"
#include "widgets/common/timeaxis.h"
#include "widgets/mesh/meshview.h"
#include "widgets/plots/synchronyplots.h"
#include "widgets/timeline/timelinepanel.h"
#include "widgets/timeline/tokentimeline.h"
#include "widgets/video/videoview.h"
#include "widgets/waveform/waveformview.h"

using namespace ls;
using ls::studio::MainWindow;

namespace {

// A generated clip: speech-like audio + a nodding speaker, `seconds` long.
QString generatedClip(const QTemporaryDir& dir, double seconds) {
    return QString::fromStdString(test::writeTestClip(dir.path(), seconds).audio);
}

// The demo clip when it is there, else a generated one.
QString clipPath(const QTemporaryDir& dir) {
    const QString demo = QStringLiteral(LS_SOURCE_DIR "/resources/demo/speaker.mp4");
    if (QFileInfo::exists(demo))
        return demo;
    return generatedClip(dir, 10);
}

// LS_SCREENSHOT_DIR=docs/images writes the README's screenshots from this test.
void screenshot(ls::studio::MainWindow& w, const char* name) {
    const QString dir = QString::fromLocal8Bit(qgetenv("LS_SCREENSHOT_DIR"));
    if (dir.isEmpty())
        return;
    QTest::qWait(300);
    w.screenshot().save(dir + "/" + name);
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
        // (The crash child autosaves where its parent test looks.)
        if (!qEnvironmentVariableIsSet("LS_CRASH_CHILD_DIR"))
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
        // The speaker video shows its first frame as soon as the clip opens.
        auto* video = w.findChild<ls::widgets::VideoView*>();
        QVERIFY(video);
        QVERIFY(s->clip().sources.video.empty() || !video->image().isNull());
        QCOMPARE(video->frameNumber(), 0);

        // Play for a moment: the playhead moves.
        press(&w, Qt::Key_Space);
        QVERIFY(w.playback()->isPlaying());
        QTRY_VERIFY_WITH_TIMEOUT(w.playback()->frame() > 3, 5000);
        press(&w, Qt::Key_Space);
        QVERIFY(!w.playback()->isPlaying());

        // Resample window r (R) until its code changes, pin window r + 1 (P). r is the first
        // window from 3 on whose distribution is open enough for a resample to move it (a
        // window whose top code holds more than top-p keeps it: its nucleus is that code).
        const auto before = s->tokens();
        int r = 3;
        auto top = [&](int k) {
            const std::vector<float> p = s->distribution(k);
            return *std::max_element(p.begin(), p.end());
        };
        while (r + 3 < s->windowCount() && top(r) > 0.6f)
            ++r;
        QVERIFY2(top(r) <= 0.6f, "no window with an open distribution");
        // A window whose code holds more than top-p cannot move: the status bar says why.
        for (int q = 0; q < s->windowCount(); ++q) {
            if (top(q) < s->sampling(q).topP + 0.01)
                continue;
            w.selectWindows({q});
            press(&w, Qt::Key_R);
            QCOMPARE(s->tokens()[size_t(q)].code, before[size_t(q)].code);
            QVERIFY2(w.statusBar()->currentMessage().contains("only candidate"),
                     qPrintable(w.statusBar()->currentMessage()));
            w.document()->undoStack()->undo();
            break;
        }
        const int pin = r + 1, taken = r + 2;
        w.selectWindows({r});
        for (int i = 0; i < 20 && s->tokens()[size_t(r)].code == before[size_t(r)].code; ++i)
            press(&w, Qt::Key_R);
        QVERIFY(s->tokens()[size_t(r)].code != before[size_t(r)].code);
        w.selectWindows({pin});
        press(&w, Qt::Key_P);
        QVERIFY(s->tokens()[size_t(pin)].pinned);
        QVERIFY(w.windowTitle().contains("*"));
        const auto edited = s->tokens();

        // Undo everything, redo everything.
        QUndoStack* undo = w.document()->undoStack();
        while (undo->canUndo())
            press(&w, Qt::Key_Z, Qt::ControlModifier);
        QCOMPARE(s->tokens()[size_t(r)].code, before[size_t(r)].code);
        QVERIFY(!s->tokens()[size_t(pin)].pinned);
        QVERIFY(!w.windowTitle().contains("*"));
        while (undo->canRedo())
            press(&w, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
        QCOMPARE(s->tokens()[size_t(r)].code, edited[size_t(r)].code);
        QVERIFY(s->tokens()[size_t(pin)].pinned);
        w.selectWindows({r, pin});
        w.playback()->seek(r * 8 + 4);
        w.timeAxis()->setVisibleRange(0, 300);
        screenshot(w, "studio-edit.png");

        // Takes for window r + 2: choosing one commits it, pinned.
        w.openTakes(taken);
        QCOMPARE(w.takesPanel()->window(), taken);
        QVERIFY(!w.takesPanel()->takes().empty());
        screenshot(w, "studio-takes.png");
        const int pick = std::min<int>(1, int(w.takesPanel()->takes().size()) - 1);
        const int code = w.takesPanel()->takes()[size_t(pick)].code;
        press(&w, Qt::Key(Qt::Key_1 + pick));
        QCOMPARE(s->tokens()[size_t(taken)].code, code);
        QVERIFY(s->tokens()[size_t(taken)].pinned);

        // Export FLAME JSON and read it back.
        const QString out = dir.path() + "/listener.json";
        QVERIFY(w.document()->exportFlameJson(out).ok());
        auto back = readFlameJson(out.toStdString());
        QVERIFY(back.ok());
        QCOMPARE(back->motion.frames(), s->frameCount());
        QVERIFY(back->motion.data() == s->motion().data());
        const std::string pins =
            "\"pins\":[" + std::to_string(pin) + "," + std::to_string(taken) + "]";
        QVERIFY2(back->provenanceJson.find(pins) != std::string::npos, pins.c_str());
    }

    // The Codebook dock fills from the model in the background; selecting a code highlights its
    // windows and plays its snippet on the 3D listener; dropping a code on a window sets that
    // token as one undoable edit.
    void codebookDockPreviewsAndDropsACode() {
        QTemporaryDir dir;
        MainWindow w;
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        QVERIFY(w.openClip(clipPath(dir), true));
        w.waitUntilIdle();
        QVERIFY2(w.document()->hasSession(), qPrintable(w.lastError()));
        w.atlasBuilder()->wait();
        widgets::CodebookDock* dock = w.codebookDock();
        Session* s = w.document()->session();
        const int codes = s->bundle().config().vq.codebookSize;
        QCOMPARE(int(dock->entries().size()), codes);
        QVERIFY(!dock->entries()[0].frames.empty());  // thumbnails rendered
        double share = 0;
        for (const auto& e : dock->entries())
            share += e.predictedShare;
        QVERIFY(std::abs(share - 1.0) < 1e-6);  // this clip's windows, all counted

        // Select the code of window 2: it is highlighted in the token row and previewed.
        const int code = s->tokens()[2].code;
        w.previewCode(code);
        QCOMPARE(w.timeline()->tokens()->highlightedCode(), code);
        QVERIFY(w.isPreviewingCode());
        QTest::qWait(200);
        w.playback()->seek(10);  // a seek ends the preview
        QVERIFY(!w.isPreviewingCode());

        // Drop another code on window 6.
        const int dropped = (s->tokens()[6].code + 1) % codes;
        widgets::TokenTimeline* row = w.timeline()->tokens();
        w.timeAxis()->showAll();
        QMimeData mime;
        mime.setData(widgets::kCodeMimeType, QByteArray::number(dropped));
        const QPointF at = row->windowRect(6).center();
        QDragEnterEvent enter(at.toPoint(), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
        QApplication::sendEvent(row, &enter);
        QVERIFY(enter.isAccepted());
        QDropEvent drop(at, Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
        QApplication::sendEvent(row, &drop);
        QCOMPARE(s->tokens()[6].code, dropped);
        QVERIFY(s->tokens()[6].pinned);
        w.document()->undoStack()->undo();
        QVERIFY(s->tokens()[6].code != dropped);

        w.previewCode(code);
        if (auto* d = qobject_cast<QDockWidget*>(dock->parentWidget())) {
            d->show();
            d->raise();
        }
        screenshot(w, "studio-codebook.png");
    }

    // File > Export MP4 renders on the worker (edits refused meanwhile) and writes a video with
    // every frame and the clip's audio.
    void exportsAnMp4() {
        QTemporaryDir dir;
        MainWindow w;
        QVERIFY(w.openClip(generatedClip(dir, 2), true));
        w.waitUntilIdle();
        QVERIFY2(w.document()->hasSession(), qPrintable(w.lastError()));
        const QString out = dir.path() + "/out/performance.mp4";
        QDir().mkpath(dir.path() + "/out");
        QVERIFY(w.exportVideoTo(out, true));
        QVERIFY(w.document()->isBusy());
        QVERIFY(!w.document()->setToken(0, 1));  // refused while rendering
        w.waitUntilIdle();
        QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
        auto info = probeMedia(out.toStdString());
        QVERIFY2(info.ok(), info.ok() ? "" : info.error().message.c_str());
        QVERIFY(info->hasVideo);
        QVERIFY(info->hasAudio);
        QCOMPARE(info->videoFrameCount, int64_t(w.document()->session()->frameCount()));

        // Cancelled: no file.
        const QString cancelled = dir.path() + "/out/cancelled.mp4";
        QVERIFY(w.exportVideoTo(cancelled, true));
        w.document()->cancel();
        w.waitUntilIdle();
        QVERIFY(!QFileInfo::exists(cancelled));
        QCOMPARE(QDir(dir.path() + "/out").entryList(QDir::Files).size(), 1);
    }

    // A video without a speaker motion track: the studio tracks the face on the worker, caches
    // the track and opens the clip with the audio+motion model; the tracked nod follows the
    // rendered one.
    void tracksAVideoWithoutAMotionTrack() {
        QTemporaryDir dir;
        qputenv("LS_TRACK_CACHE_DIR", (dir.path() + "/tracks").toLocal8Bit());
        const QString wav = generatedClip(dir, 3);
        auto known = readMotionFile((dir.path() + "/speaker.json").toStdString());
        QVERIFY(known.ok());
        QDir().mkpath(dir.path() + "/video");
        const QString video = dir.path() + "/video/interview.mp4";
        PerformanceVideoSettings settings;
        settings.width = settings.height = 320;
        settings.audioPath = wav.toStdString();
        const ProxyHead head;
        auto rendered =
            renderPerformanceVideo(head, *known, settings, video.toStdString(), nullProgress());
        QVERIFY2(rendered.ok(), rendered.ok() ? "" : rendered.error().message.c_str());

        MainWindow w;
        QVERIFY(w.openClip(video, true));
        w.waitUntilIdle();
        QVERIFY2(w.document()->hasSession(), qPrintable(w.lastError()));
        const Clip& clip = w.document()->session()->clip();
        QVERIFY(clip.speakerMotion.has_value());
        QCOMPARE(QString::fromStdString(clip.sources.speakerMotion),
                 ls::studio::trackCachePath(video));
        QVERIFY(w.document()->session()->bundle().config().predictor.speakerInput !=
                SpeakerInput::Audio);
        const std::vector<double> a = known->pitchSeries(), b = clip.speakerMotion->pitchSeries();
        const size_t n = std::min(a.size(), b.size());
        const double r = pearson(std::vector<double>(a.begin(), a.begin() + long(n)),
                                 std::vector<double>(b.begin(), b.begin() + long(n)));
        QVERIFY2(r > 0.8, qPrintable(QString::number(r)));
        qputenv("LS_TRACK_CACHE_DIR", QByteArray());
    }

    // Audio alone (no video, no motion file): the audio-only model listens, and the status bar
    // says so.
    void marksTheCuesAndCountsTheAnsweredPauses() {
        // The test clip's structure is known: 1 s of speech, 0.5 s of pause, repeated; in 10 s
        // pauses start at 1.0, 2.5, ..., 8.5 s, and the 2 s response window of the first five
        // lies inside the clip.
        QTemporaryDir dir;
        MainWindow w;
        w.resize(1400, 900);
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        QVERIFY(w.openClip(generatedClip(dir, 10), true));
        w.waitUntilIdle();
        QVERIFY2(w.document()->hasSession(), qPrintable(w.lastError()));
        const auto& markers = w.timeline()->waveform()->cueMarkers();
        std::vector<int> pauses;
        for (const widgets::CueMarker& m : markers)
            if (m.kind == widgets::CueMarker::Kind::Pause)
                pauses.push_back(m.frame);
        QCOMPARE(int(pauses.size()), 6);
        for (int i = 0; i < 6; ++i)
            QVERIFY2(std::abs(pauses[size_t(i)] - (30 + 45 * i)) <= 4,
                     qPrintable(QString::number(pauses[size_t(i)])));
        QVERIFY(markers.front().tip.startsWith("Pause"));

        // The counter is the performance's own verdicts, and follows every edit.
        auto expected = [&w]() {
            Session* s = w.document()->session();
            const CueTally t = tallyCues(
                judgeCues(speechCues(analyseSpeech(s->clip().audio), kDefaultFps), s->motion()),
                "pause_onset");
            QString text = QStringLiteral("responds to %1 of %2 pauses (%3 nods)")
                               .arg(t.responded)
                               .arg(t.scored)
                               .arg(t.nods);
            if (t.medianLatency >= 0)
                text += QStringLiteral(", typically %1 s after")
                            .arg(QString::number(t.medianLatency / kDefaultFps, 'f', 2));
            return text;
        };
        widgets::SynchronyPlots* plots = w.synchronyPlots();
        QCOMPARE(plots->cueCounter(widgets::SynchronyPlots::Nod), expected());
        QVERIFY(plots->cueCounter(widgets::SynchronyPlots::Nod).contains(" of 5 pauses"));
        QVERIFY2(!plots->cueCounter(widgets::SynchronyPlots::Nod).startsWith("responds to 0 ") ==
                     plots->cueCounter(widgets::SynchronyPlots::Nod).contains(", typically "),
                 qPrintable(plots->cueCounter(widgets::SynchronyPlots::Nod)));
        QCOMPARE(plots->cueSeries(widgets::SynchronyPlots::Nod, true)->count() +
                     plots->cueSeries(widgets::SynchronyPlots::Nod, false)->count(),
                 5);
        w.selectWindows({4, 5, 6, 7, 8, 9, 10});
        w.activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(&w));
        press(&w, Qt::Key_R);
        w.waitUntilIdle();
        QCOMPARE(plots->cueCounter(widgets::SynchronyPlots::Nod), expected());
    }

    // The transport's guidance box shows the model's guidance and sets it for the selected
    // windows, as one undoable edit.
    void guidanceBoxSetsTheSelectedWindowsGuidance() {
        QTemporaryDir dir;
        MainWindow w;
        QVERIFY(w.openClip(generatedClip(dir, 6), true));
        w.waitUntilIdle();
        QVERIFY2(w.document()->hasSession(), qPrintable(w.lastError()));
        Session* s = w.document()->session();
        auto* box = w.findChild<QDoubleSpinBox*>("guidance");
        QVERIFY(box);
        const double modelGuidance = s->bundle().config().sampling.guidance;
        QVERIFY(s->bundle().config().predictor.hasNullSpeaker());
        QVERIFY(box->isEnabled());
        QCOMPARE(box->value(), modelGuidance);
        w.selectWindows({2, 3});
        box->setValue(1.0);
        w.waitUntilIdle();
        QCOMPARE(s->sampling(2).guidance, 1.0);
        QCOMPARE(s->sampling(3).guidance, 1.0);
        QCOMPARE(s->sampling(0).guidance, modelGuidance);
        QCOMPARE(s->sampling(4).guidance, modelGuidance);
        w.document()->undoStack()->undo();
        w.waitUntilIdle();
        QCOMPARE(s->sampling(2).guidance, modelGuidance);
    }

    // Edit > Intensity and Smoothing: live while the dialog is open, one undo step, Cancel
    // takes it back exactly; reopening the range edits it; Shift+I clears it.
    void intensityDialogAppliesLiveAndCancelsExactly() {
        QTemporaryDir dir;
        MainWindow w;
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        w.activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(&w));
        QVERIFY(w.openClip(clipPath(dir), true));
        w.waitUntilIdle();
        QVERIFY2(w.document()->hasSession(), qPrintable(w.lastError()));
        Session* s = w.document()->session();
        const MotionMatrix original = s->motion().data();
        QUndoStack* undo = w.document()->undoStack();
        const int index = undo->index();
        const int begin = 20 * 8, end = 41 * 8;
        {
            ls::studio::IntensityDialog dialog(w.document(), begin, end, &w);
            dialog.show();
            dialog.setValues(0.5, 0.5, 0.0, 6);
            const MotionMatrix& m = s->motion().data();
            QCOMPARE(m(200, 1), 0.5f * original(200, 1));
            QCOMPARE(m(200, kRotationOffset), 0.5f * original(200, kRotationOffset));
            QVERIFY(m.row(begin - 7) == original.row(begin - 7));
            QVERIFY(m.row(end + 6) == original.row(end + 6));
            dialog.setValues(0.5, 0.2, 2.0, 6);
            QCOMPARE(undo->index(), index);  // no step until OK
            auto* row = w.findChild<ls::widgets::TokenTimeline*>();
            QVERIFY(row);
            QCOMPARE(int(row->adjustedRanges().size()), 1);
            QVERIFY(row->toolTipText(25).contains("face 50%, head 20%"));
            const QString shots = QString::fromLocal8Bit(qgetenv("LS_SCREENSHOT_DIR"));
            if (!shots.isEmpty()) {
                w.selectWindows({20, 30, 40});
                w.playback()->seek(200);
                w.timeAxis()->setVisibleRange(0, 600);
                QTest::qWait(300);
                dialog.grab().save(shots + "/studio-intensity-dialog.png");
                screenshot(w, "studio-intensity.png");
            }
            dialog.reject();
        }
        QCOMPARE(undo->index(), index);
        QVERIFY(!undo->canRedo());  // nothing cancelled is left to redo
        QVERIFY(s->adjustments().empty());
        QVERIFY(s->motion().data() == original);
        {
            ls::studio::IntensityDialog dialog(w.document(), begin, end, &w);
            dialog.setValues(0.5, 1.0, 0.0, 6);
            dialog.setValues(0.6, 1.0, 0.0, 6);
            dialog.setValues(0.5, 1.0, 0.0, 6);
            dialog.accept();
        }
        QCOMPARE(undo->index(), index + 1);  // one step for all the dialog's changes
        QVERIFY(w.windowTitle().contains("*"));
        QCOMPARE(s->motion().data()(200, 1), 0.5f * original(200, 1));
        const MotionMatrix halved = s->motion().data();
        undo->undo();
        QVERIFY(s->motion().data() == original);
        undo->redo();
        QVERIFY(s->motion().data() == halved);
        {  // The range's adjustment comes back into the dialog.
            ls::studio::IntensityDialog dialog(w.document(), begin, end, &w);
            QCOMPARE(dialog.adjustment().expressionGain, 0.5);
            dialog.reject();
        }
        QCOMPARE(undo->index(), index + 1);
        {  // An older adjustment under a newer, overlapping one is edited in place: setting its
           // own values again changes nothing and leaves no undo step.
            MotionAdjustment later;
            later.begin = 180;
            later.end = 260;
            later.rotationGain = 2.0;
            QVERIFY(w.document()->edit(
                QStringLiteral("second"),
                ls::studio::StudioDocument::adjustmentsOperation({s->adjustments()[0], later})));
            const std::vector<MotionAdjustment> list = s->adjustments();
            const int at = undo->index();
            ls::studio::IntensityDialog dialog(w.document(), begin, end, &w);
            dialog.setValues(0.6, 1.0, 0.0, 6);
            dialog.setValues(0.5, 1.0, 0.0, 6);
            dialog.accept();
            QVERIFY(s->adjustments() == list);
            QCOMPARE(undo->index(), at);
        }
        w.selectWindows({25});
        press(&w, Qt::Key_I, Qt::ShiftModifier);
        QVERIFY(s->adjustments().empty());
        QVERIFY(s->motion().data() == original);
        QVERIFY(w.findChild<ls::widgets::TokenTimeline*>()->adjustedRanges().empty());
    }

    // Edit > Steer Selection: "more nods" re-derives the selected windows toward codes that
    // turn the head, live; one undo step; Cancel restores the codes exactly; pins hold.
    void steerDialogReweightsTheSelectionAndCancelsExactly() {
        QTemporaryDir dir;
        MainWindow w;
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        QVERIFY(w.openClip(clipPath(dir), true));
        w.waitUntilIdle();
        QVERIFY2(w.document()->hasSession(), qPrintable(w.lastError()));
        Session* s = w.document()->session();
        QVERIFY(s->prepareSteering().ok());
        QVERIFY(w.document()->setPinned({50}, true));
        const auto before = s->tokens();
        const MotionMatrix original = s->motion().data();
        QUndoStack* undo = w.document()->undoStack();
        const int index = undo->index();
        const int begin = 40, end = 100;
        auto pitchRange = [&]() {  // mean range of pitch per second over the stretch
            const MotionMatrix& m = s->motion().data();
            double sum = 0;
            int n = 0;
            for (int t = begin * 8; t + 30 <= end * 8; t += 30, ++n) {
                const auto p = m.col(kRotationOffset).segment(t, 30);
                sum += double(p.maxCoeff() - p.minCoeff());
            }
            return sum / n;
        };
        const double plain = pitchRange();
        {
            ls::studio::SteerDialog dialog(w.document(), begin, end, &w);
            dialog.show();
            dialog.setStrengths({2.0, 0.0, 0.0, 0.0});
            QVERIFY2(pitchRange() > 1.2 * plain,
                     qPrintable(QStringLiteral("%1 vs %2").arg(pitchRange()).arg(plain)));
            QCOMPARE(s->sampling(begin).steer[0], 2.0);
            auto* row = w.findChild<ls::widgets::TokenTimeline*>();
            QVERIFY(row);
            QCOMPARE(int(row->adjustedRanges().size()), 1);
            QVERIFY2(row->toolTipText(60).contains("steered: nod +2.0"),
                     qPrintable(row->toolTipText(60)));
            QCOMPARE(s->tokens()[50].code, before[50].code);  // pinned
            for (int k = 0; k < begin; ++k)
                QCOMPARE(s->tokens()[size_t(k)].code, before[size_t(k)].code);
            const auto steered = s->tokens();
            dialog.redraw();
            QVERIFY(s->tokens() != steered);
            QCOMPARE(s->tokens()[50].code, before[50].code);
            QCOMPARE(undo->index(), index);
            const QString shots = QString::fromLocal8Bit(qgetenv("LS_SCREENSHOT_DIR"));
            if (!shots.isEmpty()) {
                QList<int> sel;
                for (int k = begin; k < end; ++k)
                    sel << k;
                w.selectWindows(sel);
                w.playback()->seek(begin * 8 + 40);
                w.timeAxis()->setVisibleRange(0, 900);
                QTest::qWait(300);
                dialog.grab().save(shots + "/studio-steer-dialog.png");
                screenshot(w, "studio-steer.png");
            }
            dialog.reject();
        }
        QCOMPARE(undo->index(), index);
        QVERIFY(!undo->canRedo());
        QVERIFY(s->tokens() == before);
        QVERIFY(s->motion().data() == original);
        QVERIFY(!s->sampling(begin).steered());
        {
            ls::studio::SteerDialog dialog(w.document(), begin, end, &w);
            dialog.setStrengths({0.0, 0.0, 0.0, 2.0});
            dialog.accept();
        }
        QCOMPARE(undo->index(), index + 1);
        QCOMPARE(s->sampling(begin + 1).steer[3], 2.0);
        undo->undo();
        QVERIFY(s->tokens() == before);
    }

    void audioAloneUsesTheAudioOnlyModel() {
        QTemporaryDir dir;
        const QString wav = generatedClip(dir, 3);
        QFile::remove(dir.path() + "/speaker.json");
        MainWindow w;
        QVERIFY(w.openClip(wav, true));
        w.waitUntilIdle();
        QVERIFY2(w.document()->hasSession(), qPrintable(w.lastError()));
        QCOMPARE(w.document()->session()->bundle().config().predictor.speakerInput,
                 SpeakerInput::Audio);
        QVERIFY(!w.document()->session()->clip().speakerMotion.has_value());
        QVERIFY2(w.statusBar()->currentMessage().contains("audio-only"),
                 qPrintable(w.statusBar()->currentMessage()));

        // New Seed generates again with the audio-only model.
        bool regenerated = false;
        w.document()->regenerate(8, [&](const Status& s) { regenerated = s.ok(); });
        w.waitUntilIdle();
        QVERIFY2(regenerated, qPrintable(w.lastError()));
        QCOMPARE(w.document()->session()->seed(), uint64_t(8));
        QCOMPARE(w.document()->session()->bundle().config().predictor.speakerInput,
                 SpeakerInput::Audio);

        // A model that needs speaker motion is refused, naming the problem; the session stays.
        const Session* before = w.document()->session();
        QVERIFY(!w.useModel(QStringLiteral(LS_SOURCE_DIR "/models/studio.lsm"), true));
        QVERIFY2(w.lastError().contains("no speaker motion track"), qPrintable(w.lastError()));
        QCOMPARE(w.document()->session(), before);
        // An audio-only model is taken, and reopening the clip falls back to it again.
        QVERIFY(w.useModel(QStringLiteral(LS_SOURCE_DIR "/models/studio-audio.lsm"), true));
        w.waitUntilIdle();
        QVERIFY(w.document()->hasSession());
        QCOMPARE(w.document()->session()->bundle().config().predictor.speakerInput,
                 SpeakerInput::Audio);
        w.setModelPath(QStringLiteral(LS_SOURCE_DIR "/models/studio.lsm"));
        QVERIFY(w.openClip(wav, true));
        w.waitUntilIdle();
        QVERIFY2(w.document()->hasSession(), qPrintable(w.lastError()));
        QCOMPARE(w.document()->session()->bundle().config().predictor.speakerInput,
                 SpeakerInput::Audio);
    }

    void theChosenFaceIsSavedAndRestoredWithTheProject() {
        QTemporaryDir dir;
        const QString faces = dir.path() + "/faces";
        QDir().mkpath(faces);
        const QString facePath = faces + "/tiny.npz";
        QVERIFY(writeNpz(facePath.toStdString(), test::tinyFlame()).ok());
        const QString project = dir.path() + "/take.lsproj";
        const int proxyVertices = ProxyHead().vertexCount();
        {
            MainWindow w;
            QVERIFY(w.openClip(generatedClip(dir, 6), true));
            w.waitUntilIdle();
            QVERIFY2(w.document()->hasSession(), qPrintable(w.lastError()));
            QVERIFY(!w.document()->isModified());
            // A file that is not a face is refused, naming it; the face shown stays.
            QVERIFY(!w.useFace(dir.path() + "/take.lsproj", true));
            QVERIFY2(w.lastError().contains("take.lsproj"), qPrintable(w.lastError()));
            QCOMPARE(w.faceName(), QStringLiteral("proxy"));
            // Choosing a face is an undoable edit of the project, and what is measured on the
            // face (the listener's lip curvature) is measured again on it.
            auto listenerLip = [&w]() {
                return w.synchronyPlots()
                    ->lineSeries(widgets::SynchronyPlots::LipCurvature)
                    .at(1)
                    ->points();
            };
            const auto lipOnProxy = listenerLip();
            QVERIFY2(w.useFace(facePath, true), qPrintable(w.lastError()));
            QVERIFY(listenerLip() != lipOnProxy);
            QCOMPARE(w.faceName(), facePath);
            QCOMPARE(w.document()->face(), facePath);
            QCOMPARE(w.meshView()->vertexCount(), test::kV);
            QVERIFY(w.document()->isModified());
            w.document()->undoStack()->undo();
            QCOMPARE(w.faceName(), QStringLiteral("proxy"));
            QCOMPARE(w.meshView()->vertexCount(), proxyVertices);
            QVERIFY(!w.document()->isModified());
            w.document()->undoStack()->redo();
            QCOMPARE(w.faceName(), facePath);
            // A refused face leaves the FLAME face shown and recorded.
            QVERIFY(!w.useFace(dir.path() + "/missing.npz", true));
            QCOMPARE(w.faceName(), facePath);
            QCOMPARE(w.document()->face(), facePath);
            QVERIFY(w.document()->save(project).ok());
        }
        // The project names the face relative to itself.
        auto stored = [&]() {
            auto json = readJsonFile(project.toStdString());
            return json.ok() ? json->value("face", std::string()) : std::string("unreadable");
        };
        QCOMPARE(QString::fromStdString(stored()), QStringLiteral("faces/tiny.npz"));
        {
            MainWindow w;
            QVERIFY(w.openClip(project, true));
            w.waitUntilIdle();
            QVERIFY2(w.document()->hasSession(), qPrintable(w.lastError()));
            QCOMPARE(w.faceName(), facePath);
            QCOMPARE(w.meshView()->vertexCount(), test::kV);
            QVERIFY(w.lastError().isEmpty());
            QVERIFY(!w.document()->isModified());
        }
        // The face file is gone: the project still opens, on the proxy head, and says so; saving
        // keeps the face it names.
        QVERIFY(QFile::remove(facePath));
        {
            MainWindow w;
            QVERIFY(w.openClip(project, true));
            w.waitUntilIdle();
            QVERIFY2(w.document()->hasSession(), qPrintable(w.lastError()));
            QCOMPARE(w.faceName(), QStringLiteral("proxy"));
            QCOMPARE(w.meshView()->vertexCount(), proxyVertices);
            QVERIFY2(w.lastError().contains("tiny.npz") && w.lastError().contains("proxy head"),
                     qPrintable(w.lastError()));
            QCOMPARE(w.document()->face(), facePath);
            QVERIFY(w.document()->save(project).ok());
        }
        QCOMPARE(QString::fromStdString(stored()), QStringLiteral("faces/tiny.npz"));
    }

    // The child half of unsavedEditsSurviveAKilledStudio (skipped in a normal run): a studio
    // with unsaved edits that, once its autosave holds them, waits to be killed.
    void crashChildEditsAndWaits() {
        const QString dir = qEnvironmentVariable("LS_CRASH_CHILD_DIR");
        if (dir.isEmpty())
            QSKIP("runs only as the child of unsavedEditsSurviveAKilledStudio");
        MainWindow w;
        QVERIFY(w.openClip(QString::fromStdString(test::writeTestClip(dir, 8).audio), true));
        w.waitUntilIdle();
        ls::studio::StudioDocument* doc = w.document();
        QVERIFY2(doc->hasSession(), qPrintable(w.lastError()));
        QVERIFY(doc->setToken(2, 9));
        QVERIFY(doc->setPinned({4}, true));
        QVERIFY(doc->resample({6, 7}));
        QString track;
        for (const TokenEntry& e : doc->session()->tokens())
            track += QStringLiteral("%1%2 ").arg(e.code).arg(e.pinned ? "p" : "");
        // The autosave timer (LS_AUTOSAVE_MS) writes studio-<pid>.lsproj; wait until it holds
        // these edits.
        const QString autosave = qEnvironmentVariable("LS_RECOVERY_DIR") +
                                 QStringLiteral("/studio-%1.lsproj").arg(qApp->applicationPid());
        auto saved = [&]() {
            auto p = readProject(autosave.toStdString());
            if (!p.ok() || p->track.tokens.size() != doc->session()->tokens().size())
                return false;
            for (size_t k = 0; k < p->track.tokens.size(); ++k)
                if (p->track.tokens[k].code != doc->session()->tokens()[k].code ||
                    p->track.tokens[k].pinned != doc->session()->tokens()[k].pinned)
                    return false;
            return true;
        };
        QTRY_VERIFY_WITH_TIMEOUT(saved(), 20000);
        std::ofstream(dir.toStdString() + "/expected.txt") << track.toStdString();
        std::printf("ready-for-kill\n");
        std::fflush(stdout);
        QTest::qWait(300000);
        QFAIL("not killed");
    }

    // Kill a studio that has unsaved edits (SIGKILL: no close event, no cleanup), start a new
    // one, recover: the same token track comes back, marked unsaved.
    void unsavedEditsSurviveAKilledStudio() {
        QTemporaryDir dir;
        const QString recovery = dir.path() + "/recovery";
        QProcess child;
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("LS_CRASH_CHILD_DIR", dir.path());
        env.insert("LS_RECOVERY_DIR", recovery);
        env.insert("LS_AUTOSAVE_MS", "300");
        child.setProcessEnvironment(env);
        child.setProcessChannelMode(QProcess::MergedChannels);
        child.start(QCoreApplication::applicationFilePath(), {"crashChildEditsAndWaits"});
        QVERIFY(child.waitForStarted());
        QByteArray output;
        QTRY_VERIFY_WITH_TIMEOUT((output += child.readAll()).contains("ready-for-kill") ||
                                     child.state() == QProcess::NotRunning,
                                 180000);
        QVERIFY2(output.contains("ready-for-kill"), output.constData());
        const qint64 pid = child.processId();
        ::kill(pid_t(pid), SIGKILL);
        QVERIFY(child.waitForFinished(10000));
        QCOMPARE(child.exitStatus(), QProcess::CrashExit);

        const auto left = recoveryFiles(recovery.toStdString());
        QCOMPARE(int(left.size()), 1);
        const QString autosave = QString::fromStdString(left.front());
        QVERIFY2(autosave.endsWith(QStringLiteral("studio-%1.lsproj").arg(pid)),
                 qPrintable(autosave));
        qputenv("LS_RECOVERY_DIR", recovery.toLocal8Bit());
        {
            MainWindow next;
            next.recoverUnsavedWork(autosave, true);
            next.waitUntilIdle();
            ls::studio::StudioDocument* doc = next.document();
            QVERIFY2(doc->hasSession(), qPrintable(next.lastError()));
            QString track;
            for (const TokenEntry& e : doc->session()->tokens())
                track += QStringLiteral("%1%2 ").arg(e.code).arg(e.pinned ? "p" : "");
            std::ifstream in(dir.path().toStdString() + "/expected.txt");
            const std::string expected((std::istreambuf_iterator<char>(in)),
                                       std::istreambuf_iterator<char>());
            QCOMPARE(track, QString::fromStdString(expected));
            QVERIFY(doc->isModified());
            QVERIFY(!QFileInfo::exists(autosave));
        }
        qputenv("LS_RECOVERY_DIR", qgetenv("LS_TEST_TMP") + "/recovery-mainwindow");
    }

    // The studio side of the malformed-input catalogue: broken projects open no session and
    // give a dialog (here its text, lastError) naming the file and the problem.
    void malformedProjectsGiveADialogNamingTheFile() {
        QTemporaryDir dir;
        const QString good = dir.path() + "/good.lsproj";
        {
            MainWindow w;
            QVERIFY(w.openClip(generatedClip(dir, 6), true));
            w.waitUntilIdle();
            QVERIFY2(w.document()->hasSession(), qPrintable(w.lastError()));
            QVERIFY(w.document()->save(good).ok());
        }
        auto text = readFileText(good.toStdString());
        QVERIFY(text.ok());
        auto json = parseJson(*text, "good");
        QVERIFY(json.ok());
        struct Case {
            const char* name;
            std::function<std::string()> make;  // the project's text
            const char* mentions;               // besides the file
            bool namesProject = true;           // or the clip file it points at
        };
        auto edited = [&](std::function<void(Json&)> edit) {
            return [&json, edit]() {
                Json j = *json;
                edit(j);
                return j.dump(1);
            };
        };
        const std::vector<Case> cases = {
            {"truncated", [&]() { return text->substr(0, text->size() / 2); }, "not valid JSON"},
            {"version", edited([](Json& j) { j["version"] = 9; }), "version 9"},
            {"not-a-project", []() { return std::string("[1, 2]"); }, "not a Listener Studio"},
            {"model-id", edited([](Json& j) { j["model"]["id"] = "studio-00000000"; }),
             "studio-00000000"},
            {"code-range", edited([](Json& j) { j["windows"][1]["code"] = 9999; }), "9999"},
            {"window-count", edited([](Json& j) {
                 j["windows"].erase(0);
                 j["sampling"][0]["end"] = j["windows"].size();
             }),
             "windows"},
            {"sampling-type", edited([](Json& j) { j["sampling"][0]["top_p"] = "high"; }),
             "sampling[0]"},
            {"clip-moved", edited([](Json& j) { j["clip"]["audio"] = "moved/clip.wav"; }),
             "clip.wav", false},
        };
        for (const Case& c : cases) {
            const QString path = dir.path() + "/" + c.name + ".lsproj";
            std::ofstream(path.toStdString()) << c.make();
            MainWindow w;
            QVERIFY(w.openClip(path, true));
            w.waitUntilIdle();
            QVERIFY2(!w.document()->hasSession(), c.name);
            const QString file = c.namesProject ? QString(c.name) + ".lsproj" : "clip.wav";
            QVERIFY2(w.lastError().contains(file) && w.lastError().contains(c.mentions),
                     qPrintable(QString(c.name) + ": " + w.lastError()));
        }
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
