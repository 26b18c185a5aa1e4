#include "widgets/waveform/waveformview.h"

#include <QHelpEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QToolTip>

#include <algorithm>
#include <cmath>

#include "core/audio/waveformpyramid.h"
#include "widgets/common/timeaxis.h"

namespace ls::widgets {

namespace {
const QColor kPauseColour(0xe8, 0xc5, 0x6a);     // pause onsets: where a nod is expected
const QColor kLaughColour(0xe0, 0x8f, 0xc0);     // laughs: where a smile is expected
const QColor kEmphasisColour(0xb8, 0xba, 0xbd);  // emphasised syllables
constexpr double kCueHitPixels = 6.0;
}  // namespace

WaveformView::WaveformView(TimeAxis* axis, QWidget* parent) : TimelineRow(axis, parent) {
    setAttribute(Qt::WA_OpaquePaintEvent);
    setMouseTracking(false);
    setCursor(Qt::IBeamCursor);
    setToolTip(tr("Speaker audio: drag to scrub, Ctrl+wheel to zoom, wheel to scroll"));
}

WaveformView::~WaveformView() = default;

void WaveformView::setWaveform(std::shared_ptr<const WaveformPyramid> pyramid) {
    m_pyramid = std::move(pyramid);
    m_peak = 1.0f;
    if (m_pyramid && m_pyramid->sampleCount() > 0) {
        const auto whole = m_pyramid->envelope(0, m_pyramid->sampleCount(), 1);
        const float peak = std::max(std::abs(whole[0].first), std::abs(whole[0].second));
        m_peak = peak > 1e-6f ? peak : 1.0f;
    }
    update();
}

void WaveformView::setAudio(const AudioBuffer& audio) {
    setWaveform(std::make_shared<const WaveformPyramid>(audio));
}

std::vector<std::pair<float, float>> WaveformView::visibleColumns() const {
    const int w = width();
    std::vector<std::pair<float, float>> columns(size_t(std::max(0, w)), {0.0f, 0.0f});
    if (!m_pyramid || m_pyramid->sampleCount() == 0 || w <= 0)
        return columns;
    const TimeAxis* axis = timeAxis();
    const double samplesPerFrame = m_pyramid->sampleRate() / axis->fps();
    const double s0 = axis->visibleStart() * samplesPerFrame;
    const double samplesPerPixel = axis->visibleSpan() * samplesPerFrame / w;
    // Only the columns that overlap the audio ask the pyramid; the rest stay (0, 0).
    const int first = std::clamp(int(std::ceil(-s0 / samplesPerPixel)), 0, w);
    const int last =
        std::clamp(int(std::floor((m_pyramid->sampleCount() - s0) / samplesPerPixel)), first, w);
    if (last <= first)
        return columns;
    const auto begin = int64_t(std::llround(s0 + first * samplesPerPixel));
    const auto end = std::min<int64_t>(m_pyramid->sampleCount(),
                                       int64_t(std::llround(s0 + last * samplesPerPixel)));
    const auto env = m_pyramid->envelope(begin, end, last - first);
    for (int i = 0; i < last - first; ++i)
        columns[size_t(first + i)] = {env[size_t(i)].first / m_peak,
                                      env[size_t(i)].second / m_peak};
    return columns;
}

void WaveformView::setCueMarkers(std::vector<CueMarker> markers) {
    m_cues = std::move(markers);
    update();
}

int WaveformView::cueMarkerAtX(double x) const {
    int best = -1;
    double bestDistance = kCueHitPixels;
    for (size_t i = 0; i < m_cues.size(); ++i) {
        const double d = std::abs(frameToX(double(m_cues[i].frame)) - x);
        if (d <= bestDistance) {
            bestDistance = d;
            best = int(i);
        }
    }
    return best;
}

bool WaveformView::event(QEvent* event) {
    if (event->type() == QEvent::ToolTip) {
        auto* help = static_cast<QHelpEvent*>(event);
        const int i = cueMarkerAtX(help->pos().x());
        if (i >= 0)
            QToolTip::showText(help->globalPos(), m_cues[size_t(i)].tip, this);
        else
            QToolTip::showText(help->globalPos(), toolTip(), this);
        return true;
    }
    return TimelineRow::event(event);
}

void WaveformView::paintCues(QPainter& p) {
    const int h = height();
    p.save();
    p.setRenderHint(QPainter::Antialiasing);
    for (const CueMarker& c : m_cues) {
        const double x0 = frameToX(double(c.frame));
        const double x1 = frameToX(double(std::max(c.endFrame, c.frame + 1)));
        if (x1 < -8 || x0 > width() + 8)
            continue;
        if (c.kind == CueMarker::Kind::Emphasis) {
            QColor tick = kEmphasisColour;
            tick.setAlpha(170);
            p.fillRect(QRectF(x0 - 0.5, 0, 1.0, 5.0), tick);
            continue;
        }
        const QColor colour = c.kind == CueMarker::Kind::Pause ? kPauseColour : kLaughColour;
        QColor band = colour;
        band.setAlpha(c.kind == CueMarker::Kind::Pause ? 22 : 34);
        p.fillRect(QRectF(x0, 0, x1 - x0, h), band);
        QColor line = colour;
        line.setAlpha(150);
        p.fillRect(QRectF(x0 - 0.5, 0, 1.0, h), line);
        // The onset glyph: a small downward triangle at the top edge.
        QPainterPath tri;
        tri.moveTo(x0 - 4.5, 0);
        tri.lineTo(x0 + 4.5, 0);
        tri.lineTo(x0, 7);
        tri.closeSubpath();
        p.fillPath(tri, colour);
    }
    p.restore();
}

void WaveformView::paintEvent(QPaintEvent* event) {
    QPainter p(this);
    const QRect r = rect();
    p.fillRect(event->rect(), palette().color(QPalette::Base));
    const TimeAxis* axis = timeAxis();

    // Selected windows: a faint accent band behind the audio.
    QColor sel = accentColour();
    sel.setAlpha(36);
    for (int wnd : axis->selectedWindows()) {
        const double x0 = frameToX(double(wnd) * axis->windowFrames());
        const double x1 = frameToX(double(wnd + 1) * axis->windowFrames());
        if (x1 >= 0 && x0 <= r.width())
            p.fillRect(QRectF(x0, 0, x1 - x0, r.height()), sel);
    }

    const double mid = r.height() / 2.0;
    const double half = r.height() / 2.0 - 3.0;
    const QColor wave(0x7f, 0xa7, 0xcf);
    QColor axisLine = palette().color(QPalette::Text);
    axisLine.setAlpha(40);
    p.fillRect(QRectF(0, std::floor(mid), r.width(), 1), axisLine);
    if (m_pyramid) {
        const auto cols = visibleColumns();
        const int x0 = std::max(0, event->rect().left() - 1);
        const int x1 = std::min(int(cols.size()), event->rect().right() + 2);
        const double endX =
            frameToX(m_pyramid->sampleCount() * axis->fps() / std::max(1, m_pyramid->sampleRate()));
        for (int x = x0; x < x1; ++x) {
            if (x >= endX)
                break;
            const auto [lo, hi] = cols[size_t(x)];
            // Each column is at least one pixel tall, so silence is a visible flat line.
            const double top = std::floor(mid - double(hi) * half);
            const double bottom = std::max(top + 1.0, std::ceil(mid - double(lo) * half));
            p.fillRect(QRectF(x, top, 1, bottom - top), wave);
        }
    }
    paintCues(p);
    paintOverlay(p);
}

void WaveformView::scrubTo(double x) {
    const int frame = frameAtX(x);
    if (frame == m_lastScrubFrame)
        return;
    m_lastScrubFrame = frame;
    Q_EMIT seekRequested(frame);
}

void WaveformView::mousePressEvent(QMouseEvent* event) {
    if (event->button() != Qt::LeftButton || timeAxis()->frameCount() == 0) {
        TimelineRow::mousePressEvent(event);
        return;
    }
    m_scrubbing = true;
    m_lastScrubFrame = -1;
    Q_EMIT scrubStarted();
    scrubTo(event->position().x());
    event->accept();
}

void WaveformView::mouseMoveEvent(QMouseEvent* event) {
    if (m_scrubbing && (event->buttons() & Qt::LeftButton)) {
        scrubTo(event->position().x());
        event->accept();
        return;
    }
    TimelineRow::mouseMoveEvent(event);
}

void WaveformView::mouseReleaseEvent(QMouseEvent* event) {
    if (m_scrubbing && event->button() == Qt::LeftButton) {
        m_scrubbing = false;
        Q_EMIT scrubFinished();
        event->accept();
        return;
    }
    TimelineRow::mouseReleaseEvent(event);
}

}  // namespace ls::widgets
