#include <QSignalSpy>
#include <QTest>

#include <cmath>
#include <memory>

#include "core/audio/audiobuffer.h"
#include "core/audio/waveformpyramid.h"
#include "widgets/common/timeaxis.h"
#include "widgets/waveform/waveformview.h"
#include "widgettestutil.h"

using namespace ls::widgets;
using namespace ls::widgets::test;

namespace {
// 10 s at 16 kHz: a 220 Hz tone at 0.5 with silence between 4 s and 6 s.
ls::AudioBuffer toneWithPause() {
    ls::AudioBuffer a;
    a.sampleRate = 16000;
    a.samples.resize(160000);
    for (size_t i = 0; i < a.samples.size(); ++i) {
        const double t = double(i) / a.sampleRate;
        a.samples[i] = (t >= 4.0 && t < 6.0) ? 0.0f : float(0.5 * std::sin(2 * M_PI * 220 * t));
    }
    return a;
}
}  // namespace

class TestWaveformView : public QObject {
    Q_OBJECT
private Q_SLOTS:
    void initTestCase() { applyDarkPalette(); }

    void pressScrubsToTheFrameUnderTheMouse_data() {
        QTest::addColumn<double>("start");
        QTest::addColumn<double>("span");
        QTest::addColumn<int>("x");
        QTest::addColumn<int>("frame");
        // 300 frames over 600 px: 2 px per frame.
        QTest::newRow("whole clip") << 0.0 << 300.0 << 301 << 150;
        QTest::newRow("zoom 5") << 100.0 << 60.0 << 300 << 130;
        QTest::newRow("zoom 18.75") << 200.0 << 16.0 << 75 << 202;
        QTest::newRow("left edge") << 0.0 << 300.0 << 0 << 0;
    }
    void pressScrubsToTheFrameUnderTheMouse() {
        QFETCH(double, start);
        QFETCH(double, span);
        QFETCH(int, x);
        QFETCH(int, frame);
        TimeAxis axis;
        axis.setFrameCount(300);  // 10 s at 30 fps
        axis.setVisibleRange(start, span);
        WaveformView w(&axis);
        w.resize(600, 80);
        w.setAudio(toneWithPause());
        QSignalSpy seek(&w, &WaveformView::seekRequested);
        QSignalSpy started(&w, &WaveformView::scrubStarted);
        press(&w, QPointF(x, 40));
        QCOMPARE(started.count(), 1);
        QCOMPARE(seek.count(), 1);
        QCOMPARE(seek.first().at(0).toInt(), frame);
        // The widget itself does not move the playhead: that is the app's answer.
        QCOMPARE(axis.playheadFrame(), 0);
    }

    void dragEmitsEachNewFrameOnce() {
        TimeAxis axis;
        axis.setFrameCount(300);
        WaveformView w(&axis);
        w.resize(600, 80);
        w.setAudio(toneWithPause());
        QSignalSpy seek(&w, &WaveformView::seekRequested);
        QSignalSpy finished(&w, &WaveformView::scrubFinished);
        press(&w, QPointF(100, 40));
        moveHeld(&w, QPointF(101, 40));  // still frame 50
        moveHeld(&w, QPointF(120, 40));
        moveHeld(&w, QPointF(700, 40));  // past the end: clamped to the last frame
        release(&w, QPointF(700, 40));
        QList<int> frames;
        for (const auto& args : seek)
            frames << args.at(0).toInt();
        QCOMPARE(frames, (QList<int>{50, 60, 299}));
        QCOMPARE(finished.count(), 1);
        moveHeld(&w, QPointF(200, 40));  // after release: nothing
        QCOMPARE(seek.count(), 3);
    }

    void ctrlWheelZoomsAboutTheMouseAndWheelScrolls() {
        TimeAxis axis;
        axis.setFrameCount(300);
        WaveformView w(&axis);
        w.resize(600, 80);
        wheel(&w, QPointF(300, 40), 240, Qt::ControlModifier);  // two notches in: x2
        QCOMPARE(axis.visibleSpan(), 150.0);
        QCOMPARE(axis.xToFrame(300, 600), 150.0);           // the frame under the mouse stayed
        wheel(&w, QPointF(300, 40), -120, Qt::NoModifier);  // scroll right by 10 % of the span
        QCOMPARE(axis.visibleStart(), 75.0 + 15.0);
    }

    void pausesAreFlatAndSpeechIsNot() {
        TimeAxis axis;
        axis.setFrameCount(300);
        WaveformView w(&axis);
        w.resize(600, 80);
        w.setAudio(toneWithPause());
        const auto cols = w.visibleColumns();
        QCOMPARE(int(cols.size()), 600);
        // 4 s..6 s is frames 120..180, pixels 240..360.
        for (int x = 245; x < 355; ++x) {
            QCOMPARE(cols[size_t(x)].first, 0.0f);
            QCOMPARE(cols[size_t(x)].second, 0.0f);
        }
        // Scaled to the peak: the tone reaches +-1.
        QVERIFY(cols[100].second > 0.99f && cols[100].first < -0.99f);

        const QImage img = w.grab().toImage();
        // Silence is a one-pixel line at the centre, not nothing and not a band.
        const QColor wave(0x7f, 0xa7, 0xcf);
        QVERIFY(near(img.pixelColor(300, 40), wave, 8) || near(img.pixelColor(300, 39), wave, 8));
        QVERIFY(near(img.pixelColor(300, 30), kBase, 8));
        QVERIFY(near(img.pixelColor(100, 10), wave, 8));
    }

    void audioShorterThanTheViewStopsDrawing() {
        TimeAxis axis;
        axis.setFrameCount(600);  // 20 s axis, 10 s of audio
        WaveformView w(&axis);
        w.resize(600, 80);
        w.setAudio(toneWithPause());
        const auto cols = w.visibleColumns();
        QVERIFY(cols[100].second > 0.9f);
        QCOMPARE(cols[400].second, 0.0f);
    }

    void playheadIsDrawnInTheAccentColour_data() {
        QTest::addColumn<int>("playhead");
        QTest::addColumn<int>("x");
        QTest::newRow("frame 30") << 30 << 60;
        QTest::newRow("frame 150 (in the pause)") << 150 << 300;
        QTest::newRow("frame 299") << 299 << 598;
    }
    void playheadIsDrawnInTheAccentColour() {
        QFETCH(int, playhead);
        QFETCH(int, x);
        TimeAxis axis;
        axis.setFrameCount(300);
        WaveformView w(&axis);
        w.resize(600, 80);
        w.setAudio(toneWithPause());
        axis.setPlayheadFrame(playhead);
        const QImage img = w.grab().toImage();
        for (int y : {2, 40, 77})
            QVERIFY2(near(img.pixelColor(x, y), kAccent, 4),
                     qPrintable(img.pixelColor(x, y).name()));
        QVERIFY(!near(img.pixelColor(x - 4, 2), kAccent, 30));
    }

    void cueMarkersAreDrawnAndNamedUnderTheMouse() {
        TimeAxis axis;
        axis.setFrameCount(300);  // 2 px per frame at 600 px
        WaveformView w(&axis);
        w.resize(600, 80);
        w.setAudio(toneWithPause());
        std::vector<CueMarker> cues;
        cues.push_back({CueMarker::Kind::Pause, 120, 150, QStringLiteral("Pause 4.00 s")});
        cues.push_back({CueMarker::Kind::Laugh, 30, 60, QStringLiteral("Laugh 1.00 s")});
        cues.push_back({CueMarker::Kind::Emphasis, 250, 255, QStringLiteral("Emphasis")});
        w.setCueMarkers(cues);
        QCOMPARE(int(w.cueMarkers().size()), 3);
        QCOMPARE(w.cueMarkerAtX(240.0), 0);  // the pause onset at frame 120
        QCOMPARE(w.cueMarkerAtX(63.0), 1);
        QCOMPARE(w.cueMarkerAtX(500.0), 2);
        QCOMPARE(w.cueMarkerAtX(400.0), -1);
        const QImage img = w.grab().toImage();
        // The onset triangle at the top edge, in the pause colour; the band over the pause is
        // a faint tint of the base, not the base itself.
        QVERIFY2(near(img.pixelColor(240, 1), QColor(0xe8, 0xc5, 0x6a), 40),
                 qPrintable(img.pixelColor(240, 1).name()));
        QVERIFY(!near(img.pixelColor(270, 20), kBase, 2));
        QVERIFY(near(img.pixelColor(340, 20), kBase, 4));  // silent, outside every cue
        w.setCueMarkers({});
        QCOMPARE(w.cueMarkerAtX(240.0), -1);
    }

    void noAudioDrawsOnlyTheBase() {
        TimeAxis axis;
        axis.setFrameCount(300);
        axis.setPlayheadFrame(150);
        WaveformView w(&axis);
        w.resize(600, 80);
        const QImage img = w.grab().toImage();
        QVERIFY(near(img.pixelColor(100, 10), kBase, 4));
        QVERIFY(near(img.pixelColor(300, 10), kAccent, 4));
    }
};

QTEST_MAIN(TestWaveformView)
#include "tst_waveformview.moc"
