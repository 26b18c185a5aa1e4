#pragma once

#include <QList>
#include <QObject>

namespace ls::widgets {

// The studio's one time axis (STUDIO.md, "One time axis"): the view state that the waveform,
// token row, heatmap and synchrony plots share so that they scale, scroll and zoom together and
// the playhead crosses all of them. It holds no performance data; the app owns the Session.
//
// Units: frames of the listener motion (30 fps by default). The visible range is
// [visibleStart, visibleStart + visibleSpan) in (fractional) frames; a view of width W pixels
// maps frame f to x = (f - visibleStart) * W / visibleSpan. Frame f covers [x(f), x(f + 1)).
// Windows are groups of windowFrames() frames: window k covers frames [k * w, (k + 1) * w).
//
// Everything is clamped: the span to [minimumSpan(), frameCount()] (at least 1), the start to
// [0, frameCount() - span], the playhead to [0, frameCount() - 1], selected windows to
// [0, windowCount()). Setters emit their signal only when the value changes.
class TimeAxis final : public QObject {
    Q_OBJECT
public:
    explicit TimeAxis(QObject* parent = nullptr);

    // Clip length in frames (>= 0) and its frame rate (> 0). Setting the frame count shows the
    // whole clip, moves the playhead to 0 when it falls outside and drops out-of-range
    // selection and loop.
    void setFrameCount(int frames);
    int frameCount() const { return m_frameCount; }
    void setFps(double fps);
    double fps() const { return m_fps; }
    // Frames per token window (8 in the model); >= 1.
    void setWindowFrames(int frames);
    int windowFrames() const { return m_windowFrames; }
    // ceil(frameCount / windowFrames).
    int windowCount() const;
    // The window frame `frame` falls in (frame / windowFrames, not clamped).
    int windowAt(int frame) const;

    double visibleStart() const { return m_start; }
    double visibleSpan() const { return m_span; }
    double visibleEnd() const { return m_start + m_span; }
    // frameCount / visibleSpan: 1 shows the whole clip, 4 a quarter of it.
    double zoom() const;
    // The narrowest span zooming allows, in frames (default 16; never above frameCount).
    double minimumSpan() const;
    void setMinimumSpan(double frames);
    void setVisibleRange(double start, double span);
    // Multiplies the zoom by `factor` (> 1 zooms in) keeping `anchorFrame` at the same place
    // on screen (e.g. the frame under the mouse).
    void zoomBy(double factor, double anchorFrame);
    void scrollBy(double frames);
    void scrollTo(double start);
    void showAll();
    // Scrolls the least amount that brings [first, last] frames into view (or centres it when it
    // does not fit).
    void ensureVisible(double first, double last);

    // Pixel mapping for a view `width` pixels wide (the inverse of each other).
    double frameToX(double frame, int width) const;
    double xToFrame(double x, int width) const;
    // The frame under pixel x: floor(xToFrame(x)) clamped to the clip.
    int frameAtX(double x, int width) const;

    int playheadFrame() const { return m_playhead; }
    void setPlayheadFrame(int frame);
    // While on (the default), a playhead set outside the visible range pages the view to it.
    void setFollowPlayhead(bool follow) { m_follow = follow; }
    bool followPlayhead() const { return m_follow; }

    // Selected windows, sorted and unique.
    const QList<int>& selectedWindows() const { return m_selection; }
    bool isWindowSelected(int window) const;
    void setSelectedWindows(QList<int> windows);
    void clearSelection() { setSelectedWindows({}); }
    // The window shift-click extends from (the last plain click); -1 for none.
    int selectionAnchor() const { return m_anchor; }
    void setSelectionAnchor(int window) { m_anchor = window; }

    // Loop range [begin, end) in frames; empty when end <= begin. The playback loop itself is
    // the app's; this is what the views show and the transport toggles.
    bool hasLoopRange() const { return m_loopEnd > m_loopBegin; }
    int loopBegin() const { return m_loopBegin; }
    int loopEnd() const { return m_loopEnd; }
    void setLoopRange(int begin, int end);
    void clearLoopRange() { setLoopRange(0, 0); }
    bool loopEnabled() const { return m_loopEnabled; }
    void setLoopEnabled(bool enabled);

Q_SIGNALS:
    void frameCountChanged(int frames);
    void visibleRangeChanged(double start, double span);
    void playheadChanged(int frame);
    void selectionChanged(const QList<int>& windows);
    void loopChanged();

private:
    void clampRange(double& start, double& span) const;

    int m_frameCount = 0;
    double m_fps = 30.0;
    int m_windowFrames = 8;
    double m_start = 0.0;
    double m_span = 1.0;
    double m_minSpan = 16.0;
    int m_playhead = 0;
    bool m_follow = true;
    QList<int> m_selection;
    int m_anchor = -1;
    int m_loopBegin = 0;
    int m_loopEnd = 0;
    bool m_loopEnabled = false;
};

}  // namespace ls::widgets
