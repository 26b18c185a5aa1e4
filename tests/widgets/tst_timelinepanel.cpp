#include <QScrollBar>
#include <QSignalSpy>
#include <QTest>

#include "widgets/common/timeaxis.h"
#include "widgets/common/timeruler.h"
#include "widgets/timeline/probabilityheatmap.h"
#include "widgets/timeline/timelinepanel.h"
#include "widgets/timeline/tokentimeline.h"
#include "widgets/waveform/waveformview.h"
#include "widgettestutil.h"

using namespace ls::widgets;
using namespace ls::widgets::test;

class TestTimelinePanel : public QObject {
    Q_OBJECT
private Q_SLOTS:
    void initTestCase() { applyDarkPalette(); }

    void rowsShareOneAxisAndTheScrollBarDrivesIt() {
        TimeAxis axis;
        TimelinePanel panel(&axis);
        QCOMPARE(panel.waveform()->timeAxis(), &axis);
        QCOMPARE(panel.tokens()->timeAxis(), &axis);
        QCOMPARE(panel.heatmap()->timeAxis(), &axis);
        QCOMPARE(panel.ruler()->timeAxis(), &axis);
        axis.setFrameCount(1800);
        axis.setVisibleRange(0, 300);
        QScrollBar* bar = panel.scrollBar();
        QCOMPARE(bar->pageStep(), 300 * 8);
        QCOMPARE(bar->maximum(), 1500 * 8);
        bar->setValue(600 * 8);
        QCOMPARE(axis.visibleStart(), 600.0);
        axis.scrollTo(900);
        QCOMPARE(bar->value(), 900 * 8);
    }

    void rowsLineUpPixelForPixel() {
        TimeAxis axis;
        axis.setFrameCount(600);
        TimelinePanel panel(&axis);
        panel.resize(1000, 260);
        panel.show();
        QVERIFY(QTest::qWaitForWindowExposed(&panel));
        const int wx = panel.waveform()->mapTo(&panel, QPoint(0, 0)).x();
        QCOMPARE(panel.tokens()->mapTo(&panel, QPoint(0, 0)).x(), wx);
        QCOMPARE(panel.heatmap()->mapTo(&panel, QPoint(0, 0)).x(), wx);
        QCOMPARE(panel.ruler()->mapTo(&panel, QPoint(0, 0)).x(), wx);
        QCOMPARE(panel.tokens()->width(), panel.waveform()->width());
        QCOMPARE(panel.heatmap()->width(), panel.waveform()->width());
    }

    void seekRequestsFromEveryRowReachThePanel() {
        TimeAxis axis;
        axis.setFrameCount(600);
        TimelinePanel panel(&axis);
        panel.resize(1000, 260);
        panel.show();
        QVERIFY(QTest::qWaitForWindowExposed(&panel));
        QSignalSpy seek(&panel, &TimelinePanel::seekRequested);
        press(panel.ruler(), QPointF(10, 5));
        release(panel.ruler(), QPointF(10, 5));
        press(panel.waveform(), QPointF(20, 20));
        release(panel.waveform(), QPointF(20, 20));
        QCOMPARE(seek.count(), 2);
        panel.setHeatmapVisible(false);
        QVERIFY(!panel.isHeatmapVisible());
    }

    void rulerTickStepGrowsWhenZoomingOut() {
        TimeAxis axis;
        axis.setFrameCount(18000);  // 10 minutes
        TimeRuler ruler(&axis);
        ruler.resize(1000, 20);
        const double wide = ruler.tickStepFrames();
        axis.setVisibleRange(0, 60);
        const double close = ruler.tickStepFrames();
        QVERIFY(wide > close);
        QVERIFY(close >= 1.0);
        QVERIFY(wide >= 18000 * 70.0 / 1000);
    }
};

QTEST_MAIN(TestTimelinePanel)
#include "tst_timelinepanel.moc"
