#pragma once

#include <QString>
#include <QWidget>

#include <array>
#include <vector>

class QChart;
class QChartView;
class QLineSeries;
class QScatterSeries;
class QValueAxis;
class QGraphicsLineItem;
class QTimer;

namespace ls::widgets {

class TimeAxis;

// A speaker cue (pause onset, laugh) and whether the listener performance answered it, for the
// glyph row of a time plot. `tip` names the cue and the response (the glyph's tooltip).
struct CueGlyph {
    int frame = 0;
    bool responded = false;
    QString tip;
};

// The synchrony panel (Qt Charts), four plots in a 2 x 2 grid:
//   lip curvature: speaker and listener (and the ground-truth listener when given)
//   nod signal (head pitch, rad): speaker and listener (and ground truth)
//   rolling PCC: one curve in [-1, 1] (e.g. rollingPearson of the speaker and listener series)
//   TLCC: correlation against lag in frames, its peak marked and labelled "peak N fr"
// The three time plots follow the shared TimeAxis (x in seconds = frame / fps over the visible
// range) and carry the accent playhead; Ctrl+wheel zooms and wheel scrolls the axis as on the
// other rows; a click asks to seek there (seekRequested).
//
// Every setter replaces the points of existing series (QXYSeries::replace) and the y range; no
// chart is rebuilt, so live edits can call them every time the listener motion changes. The
// time plots hold only the visible frames' points, decimated to min/max pairs when there are
// more than two per pixel column (at least 200 columns), so updates cost the same for a
// one-minute and a ten-minute clip. Series are indexed by frame; non-finite values are skipped;
// the y range fits the whole series (it does not jump while scrolling).
class SynchronyPlots final : public QWidget {
    Q_OBJECT
public:
    enum Plot { LipCurvature = 0, Nod = 1, RollingPcc = 2, Tlcc = 3 };

    explicit SynchronyPlots(TimeAxis* axis, QWidget* parent = nullptr);

    void setLipCurvature(const std::vector<double>& speaker, const std::vector<double>& listener);
    void setNod(const std::vector<double>& speaker, const std::vector<double>& listener);
    // The ground-truth listener's curves (lip curvature, nod); empty vectors hide them.
    void setGroundTruth(const std::vector<double>& lipCurvature, const std::vector<double>& nod);
    void clearGroundTruth() { setGroundTruth({}, {}); }
    // `windowFrames` and `what` only label the plot ("Rolling PCC: nod, 2.0 s window").
    void setRollingPcc(const std::vector<double>& pcc, int windowFrames,
                       const QString& what = QString());
    // curve[L] = correlation at lag L frames (ls::tlcc); the peak is ls::peakLag(curve).
    void setTlcc(const std::vector<double>& curve, const QString& what = QString());
    // -1 before a TLCC curve is set.
    int tlccPeakLag() const { return m_peakLag; }

    // Per-cue glyphs along the top of a time plot (filled: responded, hollow: not) and its
    // counter (e.g. "responds to 9 of 12 pauses"), shown after the plot's title. Empty clears.
    void setCueResponses(Plot plot, const std::vector<CueGlyph>& glyphs, const QString& counter);
    QString cueCounter(Plot plot) const;
    // The glyph series of a time plot (responded or not), for tests.
    QScatterSeries* cueSeries(Plot plot, bool responded) const;

    QChart* chart(Plot plot) const;
    QChartView* chartView(Plot plot) const;
    // The series of a plot in drawing order (lip/nod: speaker, listener, ground truth; rolling
    // PCC: curve; TLCC: curve, peak marker line, peak point).
    QList<QLineSeries*> lineSeries(Plot plot) const;
    QScatterSeries* tlccPeakPoint() const { return m_peakPoint; }
    // The playhead line's x in the chart view's pixels (for tests); < 0 when hidden.
    double playheadX(Plot plot) const;

    QSize sizeHint() const override { return {900, 360}; }

Q_SIGNALS:
    void seekRequested(int frame);

protected:
    bool eventFilter(QObject* watched, QEvent* event) override;
    // Follows palette and font changes (the studio style may be applied after construction).
    void changeEvent(QEvent* event) override;

private:
    struct TimePlot {
        QChart* chart = nullptr;
        QChartView* view = nullptr;
        QValueAxis* x = nullptr;
        QValueAxis* y = nullptr;
        QList<QLineSeries*> series;
        std::vector<std::vector<double>> data;  // per series, by frame (what the setters gave)
        // A 2-pixel child widget over the view's viewport, not an item in the chart's scene: a
        // scene change reaches the viewport one event-loop pass later, so in the studio each
        // playhead move cost a second whole-window GL composition after the 3D view's frame;
        // a moved child widget repaints its two strips in the same pass.
        QWidget* playhead = nullptr;
        bool fixedY = false;
        QString title;                     // without the counter
        QString counter;                   // per-cue counter ("" = none)
        std::vector<CueGlyph> glyphs;      // as given
        QScatterSeries* hits = nullptr;    // glyphs of answered cues
        QScatterSeries* misses = nullptr;  // glyphs of unanswered cues
    };

    TimePlot makePlot(const QString& title, const QString& yLabel);
    QLineSeries* addSeries(TimePlot& plot, const QString& name, const QColor& colour,
                           Qt::PenStyle style = Qt::SolidLine);
    void fitY(TimePlot& plot);
    // Puts the glyphs just under the top of the y range (after every fit).
    void placeGlyphs(TimePlot& plot);
    void showGlyphTip(TimePlot& plot, const QPoint& viewPos, const QPoint& globalPos);
    void setData(TimePlot& plot, int index, const std::vector<double>& values);
    // Hands each series the points of the visible frames only, at most two per pixel bucket
    // (min and max, in time order), so the cost of an update or a scroll does not grow with
    // the clip's length.
    void refreshSeries(TimePlot& plot);
    void followAxis();
    void updatePlayheads();
    void updatePlayhead(TimePlot& plot);
    void styleChart(QChart* chart);
    void applyPalette();

    TimeAxis* m_axis = nullptr;
    std::array<TimePlot, 4> m_plots;
    QScatterSeries* m_peakPoint = nullptr;
    int m_peakLag = -1;
};

}  // namespace ls::widgets
