#include <QChart>
#include <QChartView>
#include <QLineSeries>
#include <QScatterSeries>
#include <QSignalSpy>
#include <QTest>
#include <QValueAxis>

#include <cmath>

#include "widgets/common/timeaxis.h"
#include "widgets/plots/rollingpearson.h"
#include "widgets/plots/synchronyplots.h"
#include "widgettestutil.h"

using namespace ls::widgets;
using namespace ls::widgets::test;

namespace {
std::vector<double> sine(int n, double period, double phase = 0) {
    std::vector<double> v(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i)
        v[size_t(i)] = std::sin(2 * M_PI * i / period + phase);
    return v;
}

double pearsonOf(const std::vector<double>& a, const std::vector<double>& b, int lo, int hi) {
    double ma = 0, mb = 0;
    for (int i = lo; i < hi; ++i) {
        ma += a[size_t(i)];
        mb += b[size_t(i)];
    }
    ma /= hi - lo;
    mb /= hi - lo;
    double sab = 0, saa = 0, sbb = 0;
    for (int i = lo; i < hi; ++i) {
        sab += (a[size_t(i)] - ma) * (b[size_t(i)] - mb);
        saa += (a[size_t(i)] - ma) * (a[size_t(i)] - ma);
        sbb += (b[size_t(i)] - mb) * (b[size_t(i)] - mb);
    }
    return sab / std::sqrt(saa * sbb);
}
}  // namespace

class TestSynchronyPlots : public QObject {
    Q_OBJECT
private Q_SLOTS:
    void initTestCase() { applyDarkPalette(); }

    void settersReplaceSeriesDataWithoutRebuilding() {
        TimeAxis axis;
        axis.setFrameCount(300);
        SynchronyPlots plots(&axis);
        const auto series = plots.lineSeries(SynchronyPlots::Nod);
        QCOMPARE(series.size(), 3);
        QChart* chart = plots.chart(SynchronyPlots::Nod);
        plots.setNod(sine(300, 60), sine(300, 60, 1.0));
        QCOMPARE(series[0]->count(), 300);
        QCOMPARE(series[1]->count(), 300);
        QCOMPARE(series[0]->at(30).x(), 1.0);  // x in seconds
        // A live edit: new data, the same chart and series objects.
        auto edited = sine(300, 60, 1.0);
        edited[100] = 3.0;
        plots.setNod(sine(300, 60), edited);
        QCOMPARE(plots.chart(SynchronyPlots::Nod), chart);
        QCOMPARE(plots.lineSeries(SynchronyPlots::Nod), series);
        QCOMPARE(series[1]->at(100).y(), 3.0);
        auto* y = qobject_cast<QValueAxis*>(chart->axes(Qt::Vertical).first());
        QVERIFY(y->max() > 3.0);  // the y range follows the data
        // Non-finite values are skipped.
        edited[50] = std::nan("");
        plots.setNod(sine(300, 60), edited);
        QCOMPARE(series[1]->count(), 299);
    }

    void longClipsHoldOnlyTheVisiblePointsDecimated() {
        TimeAxis axis;
        axis.setFrameCount(18000);  // ten minutes
        SynchronyPlots plots(&axis);
        plots.resize(1400, 440);
        plots.show();
        QVERIFY(QTest::qWaitForWindowExposed(&plots));
        auto spiky = sine(18000, 90);
        spiky[9001] = 5.0;  // one spike must survive decimation
        plots.setNod(spiky, sine(18000, 45));
        QLineSeries* s = plots.lineSeries(SynchronyPlots::Nod)[0];
        const int columns =
            std::max(200, int(plots.chart(SynchronyPlots::Nod)->plotArea().width()));
        QVERIFY2(s->count() <= 2 * columns && s->count() >= columns,
                 qPrintable(QString::number(s->count())));
        bool spike = false;
        for (const QPointF& p : s->points())
            spike = spike || p.y() == 5.0;
        QVERIFY(spike);
        // Zoomed to 20 s (fewer frames than two per pixel column): the raw points of the
        // visible frames, plus one each side.
        axis.setVisibleRange(6000, 600);
        QCOMPARE(s->count(), 602);
        QCOMPARE(s->at(0).x(), 5999 / 30.0);
        // The y range covers the whole series, so it does not jump while scrolling.
        auto* y =
            qobject_cast<QValueAxis*>(plots.chart(SynchronyPlots::Nod)->axes(Qt::Vertical).first());
        QVERIFY(y->max() >= 5.0);
    }

    void groundTruthShowsAndHides() {
        TimeAxis axis;
        axis.setFrameCount(100);
        SynchronyPlots plots(&axis);
        QLineSeries* truth = plots.lineSeries(SynchronyPlots::LipCurvature)[2];
        QVERIFY(!truth->isVisible() || truth->count() == 0);
        plots.setGroundTruth(sine(100, 30), sine(100, 20));
        QVERIFY(truth->isVisible());
        QCOMPARE(truth->count(), 100);
        QCOMPARE(plots.lineSeries(SynchronyPlots::Nod)[2]->count(), 100);
        plots.clearGroundTruth();
        QVERIFY(!truth->isVisible());
        QCOMPARE(truth->count(), 0);
    }

    void tlccPeakIsMarkedAndLabelled() {
        TimeAxis axis;
        SynchronyPlots plots(&axis);
        QCOMPARE(plots.tlccPeakLag(), -1);
        std::vector<double> curve(61);
        for (int l = 0; l <= 60; ++l)
            curve[size_t(l)] = std::exp(-0.5 * std::pow((l - 17) / 5.0, 2)) * 0.62;
        plots.setTlcc(curve);
        QCOMPARE(plots.tlccPeakLag(), 17);
        QCOMPARE(plots.tlccPeakPoint()->count(), 1);
        QCOMPARE(plots.tlccPeakPoint()->at(0).x(), 17.0);
        QVERIFY(plots.tlccPeakPoint()->name().contains("17 fr"));
        QVERIFY(plots.tlccPeakPoint()->name().contains("0.62"));
        QVERIFY(plots.chart(SynchronyPlots::Tlcc)->title().contains("peak 17 fr"));
        QCOMPARE(plots.tlccPeakPoint()->pointLabelsFormat(), QStringLiteral("@xPoint fr"));
        plots.setTlcc({});
        QCOMPARE(plots.tlccPeakLag(), -1);
        QCOMPARE(plots.tlccPeakPoint()->count(), 0);
    }

    void timePlotsFollowTheSharedAxis() {
        TimeAxis axis;
        axis.setFrameCount(900);
        SynchronyPlots plots(&axis);
        plots.resize(900, 400);
        plots.show();
        QVERIFY(QTest::qWaitForWindowExposed(&plots));
        axis.setVisibleRange(300, 150);  // 10 s .. 15 s
        for (auto which :
             {SynchronyPlots::LipCurvature, SynchronyPlots::Nod, SynchronyPlots::RollingPcc}) {
            auto* x = qobject_cast<QValueAxis*>(plots.chart(which)->axes(Qt::Horizontal).first());
            QCOMPARE(x->min(), 10.0);
            QCOMPARE(x->max(), 15.0);
        }
        // The TLCC plot is over lag, not time.
        auto* lag = qobject_cast<QValueAxis*>(
            plots.chart(SynchronyPlots::Tlcc)->axes(Qt::Horizontal).first());
        QCOMPARE(lag->min(), 0.0);

        // The playhead line moves with the axis and hides outside the view.
        axis.setFollowPlayhead(false);
        axis.setPlayheadFrame(330);
        const double a = plots.playheadX(SynchronyPlots::Nod);
        axis.setPlayheadFrame(420);
        const double b = plots.playheadX(SynchronyPlots::Nod);
        QVERIFY2(a > 0 && b > a, qPrintable(QStringLiteral("%1 %2").arg(a).arg(b)));
        axis.setPlayheadFrame(600);
        QCOMPARE(plots.playheadX(SynchronyPlots::Nod), -1.0);

        // The playhead is drawn in the accent colour.
        axis.setPlayheadFrame(375);
        const double x = plots.playheadX(SynchronyPlots::Nod);
        QChartView* view = plots.chartView(SynchronyPlots::Nod);
        const QImage shot = view->grab().toImage();
        const QRectF area = plots.chart(SynchronyPlots::Nod)->plotArea();
        const int px = int(std::round(x)), py = int(area.center().y());
        bool found = false;
        for (int dx = -1; dx <= 1; ++dx)
            found = found || near(shot.pixelColor(px + dx, py), kAccent, 30);
        QVERIFY2(found, qPrintable(shot.pixelColor(px, py).name()));

        // Clicking a time plot asks to seek to the frame there.
        QSignalSpy seek(&plots, &SynchronyPlots::seekRequested);
        press(view->viewport(), QPointF(x, area.center().y()));
        QCOMPARE(seek.count(), 1);
        QVERIFY(std::abs(seek.last().at(0).toInt() - 375) <= 1);
        // Ctrl+wheel over a plot zooms the shared axis.
        wheel(view->viewport(), QPointF(x, area.center().y()), 240, Qt::ControlModifier);
        QCOMPARE(axis.visibleSpan(), 75.0);
    }

    void rollingPearsonMatchesTheDefinition_data() {
        QTest::addColumn<int>("window");
        QTest::addColumn<int>("t");
        QTest::newRow("w 30, middle") << 30 << 100;
        QTest::newRow("w 30, start (clipped)") << 30 << 3;
        QTest::newRow("w 61, end (clipped)") << 61 << 198;
        QTest::newRow("w 2") << 2 << 50;
    }
    void rollingPearsonMatchesTheDefinition() {
        QFETCH(int, window);
        QFETCH(int, t);
        std::vector<double> a = sine(200, 37), b = sine(200, 23, 0.4);
        for (int i = 0; i < 200; ++i)
            b[size_t(i)] += 0.001 * i;
        const auto r = rollingPearson(a, b, window);
        QCOMPARE(int(r.size()), 200);
        const int lo = std::max(0, t - window / 2), hi = std::min(200, t - window / 2 + window);
        QVERIFY(std::abs(r[size_t(t)] - pearsonOf(a, b, lo, hi)) < 1e-9);
    }

    void followsPaletteChanges() {
        TimeAxis axis;
        SynchronyPlots plots(&axis);
        QPalette p = plots.palette();
        p.setColor(QPalette::Base, QColor(10, 20, 30));
        p.setColor(QPalette::Text, QColor(200, 210, 220));
        plots.setPalette(p);
        QCOMPARE(plots.chart(SynchronyPlots::Nod)->backgroundBrush().color(), QColor(10, 20, 30));
        QCOMPARE(plots.chart(SynchronyPlots::Tlcc)->titleBrush().color(), QColor(200, 210, 220));
    }

    void cueGlyphsAndCounterFollowTheAnswers() {
        TimeAxis axis;
        axis.setFrameCount(300);
        SynchronyPlots plots(&axis);
        plots.setNod(sine(300, 60), sine(300, 60, 1.0));
        const QString title = plots.chart(SynchronyPlots::Nod)->title();
        std::vector<CueGlyph> glyphs{{30, true, QStringLiteral("a")},
                                     {120, false, QStringLiteral("b")},
                                     {210, true, QStringLiteral("c")}};
        plots.setCueResponses(SynchronyPlots::Nod, glyphs,
                              QStringLiteral("responds to 2 of 3 pauses (2 nods)"));
        QCOMPARE(plots.cueCounter(SynchronyPlots::Nod),
                 QStringLiteral("responds to 2 of 3 pauses (2 nods)"));
        QVERIFY(plots.chart(SynchronyPlots::Nod)
                    ->title()
                    .endsWith("responds to 2 of 3 pauses (2 nods)"));
        QScatterSeries* hits = plots.cueSeries(SynchronyPlots::Nod, true);
        QScatterSeries* misses = plots.cueSeries(SynchronyPlots::Nod, false);
        QVERIFY(hits && misses);
        QCOMPARE(hits->count(), 2);
        QCOMPARE(misses->count(), 1);
        QCOMPARE(hits->at(0).x(), 1.0);    // frame 30 at 30 fps
        QCOMPARE(misses->at(0).x(), 4.0);  // frame 120
        // Glyphs ride just under the top of the y range, and stay there when it moves.
        auto* y =
            qobject_cast<QValueAxis*>(plots.chart(SynchronyPlots::Nod)->axes(Qt::Vertical).first());
        QVERIFY(hits->at(0).y() < y->max() && hits->at(0).y() > 0.5 * (y->max() + y->min()));
        auto big = sine(300, 60, 0.0);
        for (double& v : big)
            v *= 10;
        plots.setNod(sine(300, 60), big);
        QVERIFY(hits->at(0).y() > 5.0 && hits->at(0).y() < y->max());
        // The lip-curvature plot has its own; the rolling PCC plot has none.
        QCOMPARE(plots.cueSeries(SynchronyPlots::LipCurvature, true)->count(), 0);
        QVERIFY(!plots.cueSeries(SynchronyPlots::RollingPcc, true));
        plots.setCueResponses(SynchronyPlots::Nod, {}, QString());
        QCOMPARE(hits->count(), 0);
        QCOMPARE(plots.chart(SynchronyPlots::Nod)->title(), title);
    }

    void rollingPearsonEdgeCases() {
        QVERIFY(rollingPearson({}, {}, 10).empty());
        const auto flat = rollingPearson(std::vector<double>(50, 1.0), sine(50, 10), 10);
        for (double v : flat)
            QCOMPARE(v, 0.0);
        const auto same = rollingPearson(sine(50, 10), sine(50, 10), 10);
        QVERIFY(std::abs(same[25] - 1.0) < 1e-9);
        QCOMPARE(int(rollingPearson(sine(50, 10), sine(40, 10), 10).size()), 40);
    }
};

QTEST_MAIN(TestSynchronyPlots)
#include "tst_synchronyplots.moc"
