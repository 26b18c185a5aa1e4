#include "widgets/plots/synchronyplots.h"

#include <QChart>
#include <QChartView>
#include <QGridLayout>
#include <QHelpEvent>
#include <QLegendMarker>
#include <QLineSeries>
#include <QMouseEvent>
#include <QScatterSeries>
#include <QToolTip>
#include <QValueAxis>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>
#include <limits>

#include "widgets/common/timeaxis.h"

namespace ls::widgets {
namespace {

const QColor kSpeakerColour(0x7f, 0xa7, 0xcf);   // as the waveform
const QColor kListenerColour(0xe0, 0x8f, 0xc0);  // the generated listener
const QColor kTruthColour(0xb8, 0xba, 0xbd);     // ground truth, dashed
const QColor kCurveColour(0x9a, 0xd1, 0x8a);     // single curves (PCC, TLCC)
const QColor kPeakColour(0xf4, 0xf4, 0xf5);
const QColor kHitColour(0x9a, 0xd1, 0x8a);   // a cue the listener answered
const QColor kMissColour(0xe0, 0x6c, 0x5f);  // a cue it let pass
constexpr double kGlyphTipPixels = 7.0;
constexpr int kPlayheadWidth = 2;

QList<QPointF> toPoints(const std::vector<double>& values, double xScale) {
    QList<QPointF> points;
    points.reserve(qsizetype(values.size()));
    for (size_t i = 0; i < values.size(); ++i)
        if (std::isfinite(values[i]))
            points.append(QPointF(double(i) * xScale, values[i]));
    return points;
}

}  // namespace

SynchronyPlots::SynchronyPlots(TimeAxis* axis, QWidget* parent)
    : QWidget(parent), m_axis(axis ? axis : new TimeAxis(this)) {
    auto* grid = new QGridLayout(this);
    grid->setContentsMargins(0, 0, 0, 0);
    grid->setSpacing(2);

    m_plots[LipCurvature] = makePlot(tr("Lip curvature"), QString());
    addSeries(m_plots[LipCurvature], tr("speaker"), kSpeakerColour);
    addSeries(m_plots[LipCurvature], tr("listener"), kListenerColour);
    addSeries(m_plots[LipCurvature], tr("ground truth"), kTruthColour, Qt::DashLine);

    m_plots[Nod] = makePlot(tr("Nod (head pitch, rad)"), QString());
    addSeries(m_plots[Nod], tr("speaker"), kSpeakerColour);
    addSeries(m_plots[Nod], tr("listener"), kListenerColour);
    addSeries(m_plots[Nod], tr("ground truth"), kTruthColour, Qt::DashLine);
    for (Plot which : {LipCurvature, Nod}) {
        TimePlot& p = m_plots[which];
        for (bool responded : {true, false}) {
            auto* g = new QScatterSeries;
            g->setName(responded ? tr("cue answered") : tr("cue not answered"));
            g->setMarkerShape(responded ? QScatterSeries::MarkerShapeCircle
                                        : QScatterSeries::MarkerShapeRectangle);
            g->setMarkerSize(responded ? 8 : 7);
            g->setColor(responded ? kHitColour : QColor(0, 0, 0, 0));
            g->setBorderColor(responded ? kHitColour.darker(160) : kMissColour);
            p.chart->addSeries(g);
            g->attachAxis(p.x);
            g->attachAxis(p.y);
            for (QLegendMarker* m : p.chart->legend()->markers(g))
                m->setVisible(false);
            (responded ? p.hits : p.misses) = g;
        }
    }

    m_plots[RollingPcc] = makePlot(tr("Rolling PCC"), QString());
    addSeries(m_plots[RollingPcc], tr("PCC"), kCurveColour);
    m_plots[RollingPcc].fixedY = true;
    m_plots[RollingPcc].y->setRange(-1.0, 1.0);
    m_plots[RollingPcc].y->setTickCount(5);

    // TLCC: lag on x, no playhead.
    TimePlot& t = m_plots[Tlcc];
    t = makePlot(tr("TLCC speaker \u2192 listener"), QString());
    // No axis title: the label unit says it, and a title left the short chart too little height
    // for its tick labels (Qt Charts elided them all to "...").
    t.x->setLabelFormat(QStringLiteral("%d fr"));
    addSeries(t, tr("TLCC"), kCurveColour);
    addSeries(t, tr("peak"), kPeakColour, Qt::DashLine);
    t.chart->legend()->markers(t.series[1]).first()->setVisible(false);
    m_peakPoint = new QScatterSeries;
    m_peakPoint->setMarkerSize(9);
    m_peakPoint->setColor(kPeakColour);
    m_peakPoint->setBorderColor(QColor(0x14, 0x15, 0x17));
    m_peakPoint->setPointLabelsVisible(true);
    m_peakPoint->setPointLabelsFormat(QStringLiteral("@xPoint fr"));
    m_peakPoint->setPointLabelsClipping(false);
    m_peakPoint->setName(tr("peak"));
    t.chart->addSeries(m_peakPoint);
    m_peakPoint->attachAxis(t.x);
    m_peakPoint->attachAxis(t.y);
    delete t.playhead;
    t.playhead = nullptr;

    grid->addWidget(m_plots[LipCurvature].view, 0, 0);
    grid->addWidget(m_plots[Nod].view, 0, 1);
    grid->addWidget(m_plots[RollingPcc].view, 1, 0);
    grid->addWidget(m_plots[Tlcc].view, 1, 1);

    connect(m_axis, &TimeAxis::visibleRangeChanged, this, &SynchronyPlots::followAxis);
    connect(m_axis, &TimeAxis::frameCountChanged, this, &SynchronyPlots::followAxis);
    connect(m_axis, &TimeAxis::playheadChanged, this, &SynchronyPlots::updatePlayheads);
    followAxis();
    setTlcc({});
    applyPalette();
}

void SynchronyPlots::styleChart(QChart* chart) {
    const QColor base = palette().color(QPalette::Base);
    const QColor text = palette().color(QPalette::Text);
    chart->setBackgroundBrush(base);
    chart->setBackgroundPen(Qt::NoPen);
    chart->setBackgroundRoundness(0);
    chart->setPlotAreaBackgroundVisible(false);
    chart->setMargins(QMargins(2, 2, 6, 2));
    chart->setAnimationOptions(QChart::NoAnimation);
    QFont title = font();
    title.setBold(true);
    chart->setTitleFont(title);
    chart->setTitleBrush(text);
    QFont small = font();
    small.setPointSizeF(font().pointSizeF() * 0.85);
    chart->legend()->setFont(small);
    chart->legend()->setLabelColor(text);
    chart->legend()->setAlignment(Qt::AlignTop);
    chart->legend()->setMarkerShape(QLegend::MarkerShapeFromSeries);
}

void SynchronyPlots::applyPalette() {
    const QColor text = palette().color(QPalette::Text);
    for (TimePlot& plot : m_plots) {
        if (!plot.chart)
            continue;
        styleChart(plot.chart);
        for (QValueAxis* a : {plot.x, plot.y}) {
            a->setLabelsColor(text);
            a->setTitleBrush(text);
        }
        plot.view->setBackgroundBrush(palette().color(QPalette::Base));
        if (plot.playhead) {
            QPalette overlay = plot.playhead->palette();
            overlay.setColor(QPalette::Window, palette().color(QPalette::Highlight));
            plot.playhead->setPalette(overlay);
        }
    }
    if (m_peakPoint)
        m_peakPoint->setPointLabelsColor(text);
}

void SynchronyPlots::changeEvent(QEvent* event) {
    if (event->type() == QEvent::PaletteChange || event->type() == QEvent::FontChange)
        applyPalette();
    QWidget::changeEvent(event);
}

SynchronyPlots::TimePlot SynchronyPlots::makePlot(const QString& title, const QString& yLabel) {
    TimePlot plot;
    plot.chart = new QChart;
    styleChart(plot.chart);
    plot.chart->setTitle(title);
    plot.title = title;
    const QColor text = palette().color(QPalette::Text);
    const QColor grid(0x3a, 0x3d, 0x42);
    QFont small = font();
    small.setPointSizeF(font().pointSizeF() * 0.85);
    plot.x = new QValueAxis;
    plot.y = new QValueAxis;
    for (QValueAxis* a : {plot.x, plot.y}) {
        a->setLabelsColor(text);
        a->setLabelsFont(small);
        a->setTitleBrush(text);
        a->setTitleFont(small);
        a->setGridLineColor(grid);
        a->setLinePenColor(grid);
        a->setMinorGridLineVisible(false);
    }
    plot.x->setLabelFormat(QStringLiteral("%.1f s"));
    plot.x->setTickCount(6);
    plot.y->setLabelFormat(QStringLiteral("%.2f"));
    plot.y->setTickCount(5);
    if (!yLabel.isEmpty())
        plot.y->setTitleText(yLabel);
    plot.chart->addAxis(plot.x, Qt::AlignBottom);
    plot.chart->addAxis(plot.y, Qt::AlignLeft);

    plot.view = new QChartView(plot.chart, this);
    plot.view->setRenderHint(QPainter::Antialiasing);
    plot.view->setBackgroundBrush(palette().color(QPalette::Base));
    plot.view->setFrameShape(QFrame::NoFrame);
    plot.view->setMinimumSize(200, 120);

    plot.playhead = new QWidget(plot.view->viewport());
    plot.playhead->setAttribute(Qt::WA_TransparentForMouseEvents);
    plot.playhead->setAutoFillBackground(true);  // in the accent colour: applyPalette
    plot.playhead->hide();
    plot.view->viewport()->installEventFilter(this);
    QChart* chart = plot.chart;
    connect(chart, &QChart::plotAreaChanged, this, [this, chart]() {
        for (TimePlot& p : m_plots) {
            if (p.chart == chart && p.playhead) {  // a time plot: its pixel columns changed
                refreshSeries(p);
                updatePlayhead(p);
            }
        }
    });
    return plot;
}

QLineSeries* SynchronyPlots::addSeries(TimePlot& plot, const QString& name, const QColor& colour,
                                       Qt::PenStyle style) {
    auto* s = new QLineSeries;
    s->setName(name);
    QPen pen(colour, 1.6);
    pen.setStyle(style);
    s->setPen(pen);
    s->setUseOpenGL(false);
    plot.chart->addSeries(s);
    s->attachAxis(plot.x);
    s->attachAxis(plot.y);
    plot.series.append(s);
    return s;
}

void SynchronyPlots::fitY(TimePlot& plot) {
    if (plot.fixedY)
        return;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int i = 0; i < plot.series.size(); ++i) {
        if (!plot.series[i]->isVisible() || size_t(i) >= plot.data.size())
            continue;
        for (double v : plot.data[size_t(i)]) {
            if (std::isfinite(v)) {
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
        }
    }
    if (!std::isfinite(lo)) {
        lo = -1.0;
        hi = 1.0;
    }
    double pad = (hi - lo) * 0.08;
    if (pad <= 1e-9)
        pad = std::max(1e-3, std::abs(hi) * 0.1);
    plot.y->setRange(lo - pad, hi + pad);
    plot.y->setTickCount(5);
    plot.y->applyNiceNumbers();  // round tick values (it may widen the range a little)
    placeGlyphs(plot);
}

void SynchronyPlots::placeGlyphs(TimePlot& plot) {
    if (!plot.hits)
        return;
    const double y = plot.y->max() - 0.06 * (plot.y->max() - plot.y->min());
    const double fps = m_axis->fps();
    QList<QPointF> hits, misses;
    for (const CueGlyph& g : plot.glyphs)
        (g.responded ? hits : misses).append(QPointF(g.frame / fps, y));
    plot.hits->replace(hits);
    plot.misses->replace(misses);
}

void SynchronyPlots::setCueResponses(Plot which, const std::vector<CueGlyph>& glyphs,
                                     const QString& counter) {
    TimePlot& p = m_plots[which];
    if (!p.hits)
        return;
    p.glyphs = glyphs;
    p.counter = counter;
    // The counter on a line of its own (chart titles are HTML): one line was cut off in a
    // half-width plot.
    p.chart->setTitle(counter.isEmpty() ? p.title
                                        : p.title.toHtmlEscaped() + QStringLiteral("<br>") +
                                              counter.toHtmlEscaped());
    placeGlyphs(p);
}

QString SynchronyPlots::cueCounter(Plot plot) const {
    return m_plots[plot].counter;
}

QScatterSeries* SynchronyPlots::cueSeries(Plot plot, bool responded) const {
    return responded ? m_plots[plot].hits : m_plots[plot].misses;
}

void SynchronyPlots::showGlyphTip(TimePlot& p, const QPoint& viewPos, const QPoint& globalPos) {
    const QPointF inChart = p.chart->mapFromScene(p.view->mapToScene(viewPos));
    const double fps = m_axis->fps();
    const CueGlyph* nearest = nullptr;
    double best = kGlyphTipPixels;
    for (const CueGlyph& g : p.glyphs) {
        QScatterSeries* s = g.responded ? p.hits : p.misses;
        const QPointF at = p.chart->mapToPosition(
            QPointF(g.frame / fps, s->count() > 0 ? s->at(0).y() : p.y->max()), s);
        const double d = std::hypot(at.x() - inChart.x(), at.y() - inChart.y());
        if (d < best) {
            best = d;
            nearest = &g;
        }
    }
    if (nearest)
        QToolTip::showText(globalPos, nearest->tip, p.view);
    else
        QToolTip::hideText();
}

void SynchronyPlots::setData(TimePlot& plot, int index, const std::vector<double>& values) {
    if (plot.data.size() < size_t(plot.series.size()))
        plot.data.resize(size_t(plot.series.size()));
    plot.data[size_t(index)] = values;
}

void SynchronyPlots::refreshSeries(TimePlot& plot) {
    const double fps = m_axis->fps();
    // One min/max pair per pixel column draws the same picture as every point.
    const int buckets = std::max(200, int(plot.chart->plotArea().width()));
    static const std::vector<double> kNone;
    for (int i = 0; i < plot.series.size(); ++i) {
        const std::vector<double>& v = size_t(i) < plot.data.size() ? plot.data[size_t(i)] : kNone;
        const int n = int(v.size());
        // One frame of margin each side so the line runs to the plot's edges.
        const int first = std::clamp(int(std::floor(m_axis->visibleStart())) - 1, 0, n);
        const int last = std::clamp(int(std::ceil(m_axis->visibleEnd())) + 1, first, n);
        QList<QPointF> points;
        if (last - first <= 2 * buckets) {
            points.reserve(last - first);
            for (int t = first; t < last; ++t)
                if (std::isfinite(v[size_t(t)]))
                    points.append(QPointF(t / fps, v[size_t(t)]));
        } else {
            points.reserve(2 * buckets);
            for (int b = 0; b < buckets; ++b) {
                const int t0 = first + int(int64_t(last - first) * b / buckets);
                const int t1 = first + int(int64_t(last - first) * (b + 1) / buckets);
                int lo = -1, hi = -1;
                for (int t = t0; t < t1; ++t) {
                    const double x = v[size_t(t)];
                    if (!std::isfinite(x))
                        continue;
                    if (lo < 0 || x < v[size_t(lo)])
                        lo = t;
                    if (hi < 0 || x > v[size_t(hi)])
                        hi = t;
                }
                if (lo < 0)
                    continue;
                const int e0 = std::min(lo, hi), e1 = std::max(lo, hi);
                points.append(QPointF(e0 / fps, v[size_t(e0)]));
                if (e1 != e0)
                    points.append(QPointF(e1 / fps, v[size_t(e1)]));
            }
        }
        plot.series[i]->replace(points);
    }
}

void SynchronyPlots::setLipCurvature(const std::vector<double>& speaker,
                                     const std::vector<double>& listener) {
    TimePlot& p = m_plots[LipCurvature];
    setData(p, 0, speaker);
    setData(p, 1, listener);
    refreshSeries(p);
    fitY(p);
}

void SynchronyPlots::setNod(const std::vector<double>& speaker,
                            const std::vector<double>& listener) {
    TimePlot& p = m_plots[Nod];
    setData(p, 0, speaker);
    setData(p, 1, listener);
    refreshSeries(p);
    fitY(p);
}

void SynchronyPlots::setGroundTruth(const std::vector<double>& lipCurvature,
                                    const std::vector<double>& nod) {
    const std::pair<Plot, const std::vector<double>*> items[] = {{LipCurvature, &lipCurvature},
                                                                 {Nod, &nod}};
    for (const auto& [which, values] : items) {
        TimePlot& p = m_plots[which];
        setData(p, 2, *values);
        p.series[2]->setVisible(!values->empty());
        refreshSeries(p);
        // A hidden series keeps its legend entry unless the marker goes too.
        for (QLegendMarker* m : p.chart->legend()->markers(p.series[2]))
            m->setVisible(!values->empty());
        fitY(p);
    }
}

void SynchronyPlots::setRollingPcc(const std::vector<double>& pcc, int windowFrames,
                                   const QString& what) {
    TimePlot& p = m_plots[RollingPcc];
    setData(p, 0, pcc);
    refreshSeries(p);
    QString title = tr("Rolling PCC");
    if (!what.isEmpty())
        title += QStringLiteral(": ") + what;
    if (windowFrames > 0)
        title += tr(" (%1 s window)").arg(windowFrames / m_axis->fps(), 0, 'f', 1);
    p.chart->setTitle(title);
}

void SynchronyPlots::setTlcc(const std::vector<double>& curve, const QString& what) {
    TimePlot& p = m_plots[Tlcc];
    p.series[0]->replace(toPoints(curve, 1.0));
    // ls::peakLag's rule (the first maximum), without linking core/metrics for one argmax.
    m_peakLag =
        curve.empty() ? -1 : int(std::max_element(curve.begin(), curve.end()) - curve.begin());
    const int maxLag = std::max(1, int(curve.size()) - 1);
    p.x->setRange(0, maxLag);
    p.x->setTickCount(std::min(maxLag, 60) >= 10 ? 7 : 3);
    double lo = -0.2, hi = 1.0;
    for (double v : curve)
        if (std::isfinite(v))
            lo = std::min(lo, v - 0.05);
    p.y->setRange(lo, hi);
    QString title = tr("TLCC speaker \u2192 listener");
    if (!what.isEmpty())
        title = tr("TLCC: %1").arg(what);
    if (m_peakLag >= 0) {
        const double r = curve[size_t(m_peakLag)];
        p.series[1]->replace(QList<QPointF>{{double(m_peakLag), lo}, {double(m_peakLag), r}});
        m_peakPoint->replace(QList<QPointF>{{double(m_peakLag), r}});
        m_peakPoint->setName(tr("peak %1 fr (r = %2)").arg(m_peakLag).arg(r, 0, 'f', 2));
        title += tr(" \u00b7 peak %1 fr").arg(m_peakLag);
    } else {
        p.series[1]->clear();
        m_peakPoint->clear();
        m_peakPoint->setName(tr("peak"));
    }
    p.chart->setTitle(title);
}

void SynchronyPlots::followAxis() {
    const double fps = m_axis->fps();
    for (Plot which : {LipCurvature, Nod, RollingPcc}) {
        TimePlot& p = m_plots[which];
        p.x->setRange(m_axis->visibleStart() / fps, m_axis->visibleEnd() / fps);
        refreshSeries(p);
    }
    updatePlayheads();
}

void SynchronyPlots::updatePlayheads() {
    for (Plot which : {LipCurvature, Nod, RollingPcc})
        updatePlayhead(m_plots[which]);
}

void SynchronyPlots::updatePlayhead(TimePlot& plot) {
    if (!plot.playhead || plot.series.isEmpty())
        return;
    const double t = m_axis->playheadFrame() / m_axis->fps();
    const QRectF area = plot.chart->plotArea();
    const double x = plot.chart->mapToPosition(QPointF(t, plot.y->min()), plot.series[0]).x();
    const bool inside =
        m_axis->frameCount() > 0 && x >= area.left() - 0.5 && x <= area.right() + 0.5;
    if (!inside) {
        plot.playhead->hide();
        plot.view->viewport()->installEventFilter(this);
        return;
    }
    // Chart coordinates are the scene's (the chart fills it); the viewport's are the view's.
    const QPoint top = plot.view->mapFromScene(plot.chart->mapToScene(QPointF(x, area.top())));
    const QPoint bottom =
        plot.view->mapFromScene(plot.chart->mapToScene(QPointF(x, area.bottom())));
    plot.playhead->setGeometry(top.x() - kPlayheadWidth / 2, top.y(), kPlayheadWidth,
                               std::max(1, bottom.y() - top.y()));
    plot.playhead->show();
}

QChart* SynchronyPlots::chart(Plot plot) const {
    return m_plots[plot].chart;
}

QChartView* SynchronyPlots::chartView(Plot plot) const {
    return m_plots[plot].view;
}

QList<QLineSeries*> SynchronyPlots::lineSeries(Plot plot) const {
    return m_plots[plot].series;
}

double SynchronyPlots::playheadX(Plot plot) const {
    const TimePlot& p = m_plots[plot];
    if (!p.playhead || p.playhead->isHidden())
        return -1.0;
    return p.playhead->x() + kPlayheadWidth / 2;
}

bool SynchronyPlots::eventFilter(QObject* watched, QEvent* event) {
    for (Plot which : {LipCurvature, Nod, RollingPcc}) {
        TimePlot& p = m_plots[which];
        if (!p.view || watched != p.view->viewport())
            continue;
        if (event->type() == QEvent::ToolTip) {
            auto* help = static_cast<QHelpEvent*>(event);
            showGlyphTip(p, help->pos(), help->globalPos());
            return true;
        }
        if (event->type() == QEvent::Wheel) {
            auto* wheel = static_cast<QWheelEvent*>(event);
            const int steps =
                wheel->angleDelta().y() != 0 ? wheel->angleDelta().y() : wheel->angleDelta().x();
            const QPointF value = p.chart->mapToValue(
                p.chart->mapFromScene(p.view->mapToScene(wheel->position().toPoint())),
                p.series[0]);
            if (wheel->modifiers() & Qt::ControlModifier)
                m_axis->zoomBy(std::pow(2.0, steps / 240.0), value.x() * m_axis->fps());
            else
                m_axis->scrollBy(-steps / 120.0 * 0.1 * m_axis->visibleSpan());
            return true;
        }
        if (event->type() == QEvent::MouseButtonPress ||
            (event->type() == QEvent::MouseMove &&
             (static_cast<QMouseEvent*>(event)->buttons() & Qt::LeftButton))) {
            auto* mouse = static_cast<QMouseEvent*>(event);
            if (event->type() == QEvent::MouseButtonPress && mouse->button() != Qt::LeftButton)
                return false;
            const QPointF inChart =
                p.chart->mapFromScene(p.view->mapToScene(mouse->position().toPoint()));
            if (!p.chart->plotArea().contains(inChart) && event->type() == QEvent::MouseButtonPress)
                return false;
            const QPointF value = p.chart->mapToValue(inChart, p.series[0]);
            const int frame = std::clamp(int(std::floor(value.x() * m_axis->fps())), 0,
                                         std::max(0, m_axis->frameCount() - 1));
            Q_EMIT seekRequested(frame);
            return true;
        }
    }
    return QWidget::eventFilter(watched, event);
}

}  // namespace ls::widgets
