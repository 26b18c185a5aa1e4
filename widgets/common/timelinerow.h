#pragma once

#include <QWidget>

class QPainter;

namespace ls::widgets {

class TimeAxis;

// Base of the rows that share the studio's time axis (waveform, token row, heatmap): frame <->
// pixel mapping over the whole widget width, Ctrl+wheel zoom about the mouse, wheel /
// Shift+wheel scroll, and the accent-coloured playhead and loop range drawn on top. Repaints
// when the axis changes; a moving playhead repaints only the strips it leaves and enters.
class TimelineRow : public QWidget {
    Q_OBJECT
public:
    // `axis` is shared and not owned; null gives the row a private one.
    explicit TimelineRow(TimeAxis* axis, QWidget* parent = nullptr);

    TimeAxis* timeAxis() const { return m_axis; }

    // Pixel x of frame `frame`'s left edge, and the frame under pixel x (clamped to the clip).
    double frameToX(double frame) const;
    int frameAtX(double x) const;

    // The accent colour (the palette's Highlight): playhead and selection.
    QColor accentColour() const;

protected:
    void wheelEvent(QWheelEvent* event) override;
    // Draws the loop range band and the playhead; subclasses call it last in paintEvent.
    void paintOverlay(QPainter& painter) const;
    // Playhead line width in pixels.
    static constexpr int kPlayheadWidth = 2;

private:
    void playheadMoved(int frame);

    TimeAxis* m_axis = nullptr;
    int m_lastPlayhead = 0;
};

}  // namespace ls::widgets
