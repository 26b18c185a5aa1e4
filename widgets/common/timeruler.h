#pragma once

#include "widgets/common/timelinerow.h"

namespace ls::widgets {

// A thin time ruler over the timeline rows: ticks at a step that keeps labels apart (frames
// when zoomed far in, else seconds), labels "m:ss" or "m:ss.f", the loop range and playhead.
// A click or drag asks to seek (seekRequested), like the waveform.
class TimeRuler final : public TimelineRow {
    Q_OBJECT
public:
    explicit TimeRuler(TimeAxis* axis, QWidget* parent = nullptr);

    // The tick step in frames for the current zoom and width (for tests).
    double tickStepFrames() const;

    QSize sizeHint() const override { return {640, 20}; }
    QSize minimumSizeHint() const override { return {120, 18}; }

Q_SIGNALS:
    void seekRequested(int frame);

protected:
    void paintEvent(QPaintEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;

private:
    int m_lastSeek = -1;
};

}  // namespace ls::widgets
