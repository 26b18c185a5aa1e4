#pragma once

#include <memory>
#include <utility>
#include <vector>

#include <QString>

#include "widgets/common/timelinerow.h"

namespace ls {
class WaveformPyramid;
struct AudioBuffer;
}  // namespace ls

namespace ls::widgets {

// A cue found in the speaker's speech, drawn on the waveform: pauses and laughs as a faint band
// over their span with a marker at the onset, emphasis as a tick. `tip` is its tooltip.
struct CueMarker {
    enum class Kind { Pause, Laugh, Emphasis };
    Kind kind = Kind::Pause;
    int frame = 0;     // onset
    int endFrame = 0;  // end of the span (> frame)
    QString tip;
};

// The speaker's audio envelope on the shared time axis: one min/max column per pixel from a
// WaveformPyramid (exact at any zoom), scaled to the clip's peak so that quiet speech reads and
// pauses show as a flat line. Selected windows are shaded, the playhead and loop range drawn on
// top. Ctrl+wheel zooms about the mouse, wheel scrolls (TimelineRow).
//
// Intents: pressing the left button and dragging scrubs: seekRequested(frame) for every new
// frame under the mouse, between scrubStarted() and scrubFinished(). The widget never moves the
// playhead itself; the app answers seekRequested by setting TimeAxis::setPlayheadFrame.
class WaveformView final : public TimelineRow {
    Q_OBJECT
public:
    explicit WaveformView(TimeAxis* axis, QWidget* parent = nullptr);
    ~WaveformView() override;

    // The audio to show (shared, read-only); frames map to samples through the axis fps and the
    // pyramid's sample rate. Null clears the view.
    void setWaveform(std::shared_ptr<const WaveformPyramid> pyramid);
    // Convenience: builds the pyramid from `audio`.
    void setAudio(const AudioBuffer& audio);
    const WaveformPyramid* waveform() const { return m_pyramid.get(); }

    // The speaker's cues (sorted by frame); empty clears them.
    void setCueMarkers(std::vector<CueMarker> markers);
    const std::vector<CueMarker>& cueMarkers() const { return m_cues; }
    // The marker whose onset glyph is under x (within a few pixels), or -1. For tooltips/tests.
    int cueMarkerAtX(double x) const;

    // The column values drawn for pixel columns [0, width()): (min, max) in the pyramid's units
    // divided by the clip peak (so within [-1, 1]); (0, 0) where there is no audio. For tests.
    std::vector<std::pair<float, float>> visibleColumns() const;

    QSize sizeHint() const override { return {640, 80}; }
    QSize minimumSizeHint() const override { return {120, 32}; }

Q_SIGNALS:
    void seekRequested(int frame);
    void scrubStarted();
    void scrubFinished();

protected:
    bool event(QEvent* event) override;
    void paintEvent(QPaintEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;

private:
    void scrubTo(double x);

    void paintCues(QPainter& p);

    std::shared_ptr<const WaveformPyramid> m_pyramid;
    std::vector<CueMarker> m_cues;
    float m_peak = 1.0f;
    bool m_scrubbing = false;
    int m_lastScrubFrame = -1;
};

}  // namespace ls::widgets
