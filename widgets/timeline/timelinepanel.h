#pragma once

#include <QWidget>

class QScrollBar;

namespace ls::widgets {

class TimeAxis;
class TimeRuler;
class WaveformView;
class TokenTimeline;
class ProbabilityHeatmap;

// The timeline dock's content, ready to place: a label column and, on one shared TimeAxis,
// the time ruler, waveform, token row and (optional) probability heatmap, with a horizontal
// scroll bar that follows and drives the axis. The rows are public so the app feeds them data
// and connects their intents directly; seekRequested merges the ruler's, waveform's and token
// row's.
class TimelinePanel final : public QWidget {
    Q_OBJECT
public:
    // `axis` is shared and not owned; null gives the panel its own.
    explicit TimelinePanel(TimeAxis* axis, QWidget* parent = nullptr);

    TimeAxis* timeAxis() const { return m_axis; }
    TimeRuler* ruler() const { return m_ruler; }
    WaveformView* waveform() const { return m_waveform; }
    TokenTimeline* tokens() const { return m_tokens; }
    ProbabilityHeatmap* heatmap() const { return m_heatmap; }
    QScrollBar* scrollBar() const { return m_scroll; }

    void setHeatmapVisible(bool visible);
    bool isHeatmapVisible() const;

Q_SIGNALS:
    void seekRequested(int frame);

private:
    void syncScrollBar();

    TimeAxis* m_axis = nullptr;
    TimeRuler* m_ruler = nullptr;
    WaveformView* m_waveform = nullptr;
    TokenTimeline* m_tokens = nullptr;
    ProbabilityHeatmap* m_heatmap = nullptr;
    QWidget* m_heatmapLabel = nullptr;
    QScrollBar* m_scroll = nullptr;
    bool m_syncing = false;
};

}  // namespace ls::widgets
