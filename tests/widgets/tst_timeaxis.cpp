#include <QSignalSpy>
#include <QTest>

#include "widgets/common/timeaxis.h"

using ls::widgets::TimeAxis;

class TestTimeAxis : public QObject {
    Q_OBJECT
private Q_SLOTS:
    void newClipShowsEverything() {
        TimeAxis a;
        QSignalSpy range(&a, &TimeAxis::visibleRangeChanged);
        a.setFrameCount(1800);
        QCOMPARE(a.visibleStart(), 0.0);
        QCOMPARE(a.visibleSpan(), 1800.0);
        QCOMPARE(a.zoom(), 1.0);
        QCOMPARE(a.windowCount(), 225);
        QCOMPARE(range.count(), 1);
    }

    void frameToPixelAndBack_data() {
        QTest::addColumn<double>("start");
        QTest::addColumn<double>("span");
        QTest::addColumn<int>("width");
        QTest::addColumn<double>("frame");
        QTest::addColumn<double>("x");
        QTest::addColumn<int>("frameAtX");
        // Whole 1800-frame clip over 900 px: 2 frames per pixel.
        QTest::newRow("zoom 1") << 0.0 << 1800.0 << 900 << 600.0 << 300.0 << 600;
        // Zoom 4: 450 frames from 450 over 900 px: 2 px per frame.
        QTest::newRow("zoom 4") << 450.0 << 450.0 << 900 << 500.0 << 100.0 << 500;
        // Zoom 18: 100 frames from 1000 over 1000 px: 10 px per frame.
        QTest::newRow("zoom 18") << 1000.0 << 100.0 << 1000 << 1012.0 << 120.0 << 1012;
        // Zoom 112.5: 16 frames (the narrowest) over 800 px: 50 px per frame.
        QTest::newRow("zoom max") << 64.0 << 16.0 << 800 << 70.0 << 300.0 << 70;
        QTest::newRow("left edge") << 0.0 << 1800.0 << 900 << 0.0 << 0.0 << 0;
        QTest::newRow("mid pixel") << 0.0 << 1800.0 << 900 << 601.0 << 300.5 << 601;
    }
    void frameToPixelAndBack() {
        QFETCH(double, start);
        QFETCH(double, span);
        QFETCH(int, width);
        QFETCH(double, frame);
        QFETCH(double, x);
        QFETCH(int, frameAtX);
        TimeAxis a;
        a.setFrameCount(1800);
        a.setVisibleRange(start, span);
        QCOMPARE(a.visibleStart(), start);
        QCOMPARE(a.visibleSpan(), span);
        QCOMPARE(a.frameToX(frame, width), x);
        QCOMPARE(a.xToFrame(x, width), frame);
        QCOMPARE(a.frameAtX(x, width), frameAtX);
    }

    void rangeIsClamped() {
        TimeAxis a;
        a.setFrameCount(1000);
        a.setVisibleRange(-50, 100);
        QCOMPARE(a.visibleStart(), 0.0);
        a.setVisibleRange(990, 100);
        QCOMPARE(a.visibleStart(), 900.0);
        a.setVisibleRange(0, 2);
        QCOMPARE(a.visibleSpan(), 16.0);
        a.setVisibleRange(0, 5000);
        QCOMPARE(a.visibleSpan(), 1000.0);
        a.setVisibleRange(std::nan(""), std::nan(""));
        QCOMPARE(a.visibleSpan(), 1000.0);
    }

    void zoomKeepsTheAnchorInPlace_data() {
        QTest::addColumn<double>("factor");
        QTest::addColumn<double>("anchor");
        QTest::newRow("in x2 at 300") << 2.0 << 300.0;
        QTest::newRow("in x8 at 900") << 8.0 << 900.0;
        QTest::newRow("in x1.41 at 10") << 1.41 << 10.0;
    }
    void zoomKeepsTheAnchorInPlace() {
        QFETCH(double, factor);
        QFETCH(double, anchor);
        TimeAxis a;
        a.setFrameCount(1800);
        a.setVisibleRange(200, 1200);
        const double before = a.frameToX(anchor, 1000);
        a.zoomBy(factor, anchor);
        QCOMPARE(a.visibleSpan(), 1200.0 / factor);
        QVERIFY(std::abs(a.frameToX(anchor, 1000) - before) < 1e-6);
        a.zoomBy(1.0 / factor, anchor);
        QVERIFY(std::abs(a.visibleSpan() - 1200.0) < 1e-6);
    }

    void scrollStaysInsideTheClip() {
        TimeAxis a;
        a.setFrameCount(600);
        a.setVisibleRange(0, 100);
        a.scrollBy(50);
        QCOMPARE(a.visibleStart(), 50.0);
        a.scrollBy(10000);
        QCOMPARE(a.visibleStart(), 500.0);
        a.ensureVisible(10, 20);
        QCOMPARE(a.visibleStart(), 10.0);
        a.ensureVisible(300, 320);
        QCOMPARE(a.visibleEnd(), 320.0);
    }

    void playheadClampsAndPagesTheView() {
        TimeAxis a;
        a.setFrameCount(600);
        a.setVisibleRange(0, 100);
        QSignalSpy moved(&a, &TimeAxis::playheadChanged);
        a.setPlayheadFrame(50);
        QCOMPARE(a.visibleStart(), 0.0);
        a.setPlayheadFrame(250);
        QVERIFY(a.visibleStart() <= 250 && a.visibleEnd() > 250);
        a.setPlayheadFrame(5000);
        QCOMPARE(a.playheadFrame(), 599);
        a.setPlayheadFrame(599);  // unchanged: no signal
        QCOMPARE(moved.count(), 3);
        QCOMPARE(moved.last().at(0).toInt(), 599);
        a.setFollowPlayhead(false);
        a.scrollTo(0);
        a.setPlayheadFrame(400);
        QCOMPARE(a.visibleStart(), 0.0);
    }

    void selectionIsSortedUniqueAndInRange() {
        TimeAxis a;
        a.setFrameCount(80);  // 10 windows
        QSignalSpy changed(&a, &TimeAxis::selectionChanged);
        a.setSelectedWindows({5, 2, 5, -1, 12, 3});
        QCOMPARE(a.selectedWindows(), (QList<int>{2, 3, 5}));
        QVERIFY(a.isWindowSelected(3));
        QVERIFY(!a.isWindowSelected(4));
        a.setSelectedWindows({3, 2, 5});
        QCOMPARE(changed.count(), 1);
        a.setFrameCount(32);  // 4 windows: 5 drops out
        QCOMPARE(a.selectedWindows(), (QList<int>{2, 3}));
    }

    void loopRange() {
        TimeAxis a;
        a.setFrameCount(100);
        QSignalSpy loop(&a, &TimeAxis::loopChanged);
        QVERIFY(!a.hasLoopRange());
        a.setLoopRange(16, 40);
        QVERIFY(a.hasLoopRange());
        QCOMPARE(a.loopBegin(), 16);
        QCOMPARE(a.loopEnd(), 40);
        a.setLoopRange(50, 50);
        QVERIFY(!a.hasLoopRange());
        a.setLoopEnabled(true);
        QCOMPARE(loop.count(), 3);
    }

    void windowOfAFrame() {
        TimeAxis a;
        QCOMPARE(a.windowAt(0), 0);
        QCOMPARE(a.windowAt(7), 0);
        QCOMPARE(a.windowAt(8), 1);
        QCOMPARE(a.windowAt(-1), -1);
    }
};

QTEST_MAIN(TestTimeAxis)
#include "tst_timeaxis.moc"
