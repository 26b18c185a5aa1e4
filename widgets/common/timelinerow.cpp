#include "widgets/common/timelinerow.h"

#include <QPainter>
#include <QWheelEvent>

#include <cmath>

#include "widgets/common/timeaxis.h"

namespace ls::widgets {

TimelineRow::TimelineRow(TimeAxis* axis, QWidget* parent)
    : QWidget(parent), m_axis(axis ? axis : new TimeAxis(this)) {
    m_lastPlayhead = m_axis->playheadFrame();
    connect(m_axis, &TimeAxis::visibleRangeChanged, this, [this]() { update(); });
    connect(m_axis, &TimeAxis::frameCountChanged, this, [this]() { update(); });
    connect(m_axis, &TimeAxis::selectionChanged, this, [this]() { update(); });
    connect(m_axis, &TimeAxis::loopChanged, this, [this]() { update(); });
    connect(m_axis, &TimeAxis::playheadChanged, this, &TimelineRow::playheadMoved);
}

double TimelineRow::frameToX(double frame) const {
    return m_axis->frameToX(frame, width());
}

int TimelineRow::frameAtX(double x) const {
    return m_axis->frameAtX(x, width());
}

QColor TimelineRow::accentColour() const {
    return palette().color(QPalette::Highlight);
}

void TimelineRow::playheadMoved(int frame) {
    // Only the two strips change (cheap during playback at 30-60 fps).
    auto strip = [this](int f) {
        const int x = int(std::floor(frameToX(f)));
        return QRect(x - 6, 0, kPlayheadWidth + 12, height());
    };
    update(strip(m_lastPlayhead));
    update(strip(frame));
    m_lastPlayhead = frame;
}

void TimelineRow::wheelEvent(QWheelEvent* event) {
    const QPoint delta = event->angleDelta();
    const int steps = delta.y() != 0 ? delta.y() : delta.x();
    if (steps == 0) {
        event->ignore();
        return;
    }
    if (event->modifiers() & Qt::ControlModifier) {
        const double anchor = m_axis->xToFrame(event->position().x(), width());
        m_axis->zoomBy(std::pow(2.0, steps / 240.0), anchor);  // one notch: x1.41
    } else {
        m_axis->scrollBy(-steps / 120.0 * 0.1 * m_axis->visibleSpan());
    }
    event->accept();
}

void TimelineRow::paintOverlay(QPainter& painter) const {
    const QColor accent = accentColour();
    if (m_axis->hasLoopRange()) {
        const double x0 = frameToX(m_axis->loopBegin()), x1 = frameToX(m_axis->loopEnd());
        QColor band = accent;
        band.setAlpha(m_axis->loopEnabled() ? 40 : 18);
        painter.fillRect(QRectF(x0, 0, x1 - x0, height()), band);
        QColor edge = accent;
        edge.setAlpha(m_axis->loopEnabled() ? 200 : 90);
        painter.fillRect(QRectF(x0, 0, x1 - x0, 3), edge);
    }
    const double x = std::floor(frameToX(m_axis->playheadFrame()));
    if (x > -kPlayheadWidth && x < width())
        painter.fillRect(QRectF(x, 0, kPlayheadWidth, height()), accent);
}

}  // namespace ls::widgets
