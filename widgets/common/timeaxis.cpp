#include "widgets/common/timeaxis.h"

#include <algorithm>
#include <cmath>

namespace ls::widgets {

TimeAxis::TimeAxis(QObject* parent) : QObject(parent) {}

void TimeAxis::setFrameCount(int frames) {
    frames = std::max(0, frames);
    if (frames == m_frameCount)
        return;
    m_frameCount = frames;
    Q_EMIT frameCountChanged(frames);
    m_start = 0.0;
    m_span = std::max(1, frames);
    Q_EMIT visibleRangeChanged(m_start, m_span);
    if (m_playhead >= std::max(1, frames))
        setPlayheadFrame(0);
    QList<int> kept;
    for (int w : m_selection)
        if (w < windowCount())
            kept.append(w);
    setSelectedWindows(kept);
    if (m_anchor >= windowCount())
        m_anchor = -1;
    if (m_loopEnd > frames)
        setLoopRange(std::min(m_loopBegin, frames), frames);
}

void TimeAxis::setFps(double fps) {
    if (fps > 0 && std::isfinite(fps))
        m_fps = fps;
}

void TimeAxis::setWindowFrames(int frames) {
    m_windowFrames = std::max(1, frames);
}

int TimeAxis::windowCount() const {
    return (m_frameCount + m_windowFrames - 1) / m_windowFrames;
}

int TimeAxis::windowAt(int frame) const {
    return frame >= 0 ? frame / m_windowFrames : -((-frame + m_windowFrames - 1) / m_windowFrames);
}

double TimeAxis::zoom() const {
    return m_frameCount > 0 ? m_frameCount / m_span : 1.0;
}

double TimeAxis::minimumSpan() const {
    return std::max(1.0, std::min(m_minSpan, double(std::max(1, m_frameCount))));
}

void TimeAxis::setMinimumSpan(double frames) {
    if (frames > 0 && std::isfinite(frames))
        m_minSpan = frames;
    setVisibleRange(m_start, m_span);
}

void TimeAxis::clampRange(double& start, double& span) const {
    const double total = std::max(1, m_frameCount);
    if (!std::isfinite(span))
        span = total;
    if (!std::isfinite(start))
        start = 0.0;
    span = std::clamp(span, minimumSpan(), total);
    start = std::clamp(start, 0.0, total - span);
}

void TimeAxis::setVisibleRange(double start, double span) {
    clampRange(start, span);
    if (start == m_start && span == m_span)
        return;
    m_start = start;
    m_span = span;
    Q_EMIT visibleRangeChanged(m_start, m_span);
}

void TimeAxis::zoomBy(double factor, double anchorFrame) {
    if (!(factor > 0) || !std::isfinite(factor))
        return;
    double span = m_span / factor;
    double dummy = 0.0;
    clampRange(dummy, span);
    // Keep the anchor at the same fraction of the view.
    const double fraction = m_span > 0 ? (anchorFrame - m_start) / m_span : 0.0;
    setVisibleRange(anchorFrame - fraction * span, span);
}

void TimeAxis::scrollBy(double frames) {
    setVisibleRange(m_start + frames, m_span);
}

void TimeAxis::scrollTo(double start) {
    setVisibleRange(start, m_span);
}

void TimeAxis::showAll() {
    setVisibleRange(0.0, std::max(1, m_frameCount));
}

void TimeAxis::ensureVisible(double first, double last) {
    if (last < first)
        std::swap(first, last);
    if (last - first >= m_span) {
        scrollTo((first + last - m_span) / 2.0);
        return;
    }
    if (first < m_start)
        scrollTo(first);
    else if (last > visibleEnd())
        scrollTo(last - m_span);
}

double TimeAxis::frameToX(double frame, int width) const {
    return (frame - m_start) * width / m_span;
}

double TimeAxis::xToFrame(double x, int width) const {
    return width > 0 ? m_start + x * m_span / width : m_start;
}

int TimeAxis::frameAtX(double x, int width) const {
    const int frame = int(std::floor(xToFrame(x, width)));
    return std::clamp(frame, 0, std::max(0, m_frameCount - 1));
}

void TimeAxis::setPlayheadFrame(int frame) {
    frame = std::clamp(frame, 0, std::max(0, m_frameCount - 1));
    if (frame == m_playhead)
        return;
    m_playhead = frame;
    if (m_follow && (frame < m_start || frame + 1 > visibleEnd())) {
        // Page so that the playhead sits near the left edge, as editors do during playback.
        scrollTo(frame - 0.05 * m_span);
    }
    Q_EMIT playheadChanged(frame);
}

bool TimeAxis::isWindowSelected(int window) const {
    return std::binary_search(m_selection.begin(), m_selection.end(), window);
}

void TimeAxis::setSelectedWindows(QList<int> windows) {
    const int count = windowCount();
    windows.erase(std::remove_if(windows.begin(), windows.end(),
                                 [count](int w) { return w < 0 || w >= count; }),
                  windows.end());
    std::sort(windows.begin(), windows.end());
    windows.erase(std::unique(windows.begin(), windows.end()), windows.end());
    if (windows == m_selection)
        return;
    m_selection = windows;
    Q_EMIT selectionChanged(m_selection);
}

void TimeAxis::setLoopRange(int begin, int end) {
    begin = std::clamp(begin, 0, m_frameCount);
    end = std::clamp(end, 0, m_frameCount);
    if (end <= begin)
        begin = end = 0;
    if (begin == m_loopBegin && end == m_loopEnd)
        return;
    m_loopBegin = begin;
    m_loopEnd = end;
    Q_EMIT loopChanged();
}

void TimeAxis::setLoopEnabled(bool enabled) {
    if (enabled == m_loopEnabled)
        return;
    m_loopEnabled = enabled;
    Q_EMIT loopChanged();
}

}  // namespace ls::widgets
