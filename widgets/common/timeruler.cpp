#include "widgets/common/timeruler.h"

#include <QMouseEvent>
#include <QPainter>

#include <cmath>

#include "widgets/common/timeaxis.h"

namespace ls::widgets {

TimeRuler::TimeRuler(TimeAxis* axis, QWidget* parent) : TimelineRow(axis, parent) {
    setAttribute(Qt::WA_OpaquePaintEvent);
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
    setFixedHeight(20);
}

double TimeRuler::tickStepFrames() const {
    const double fps = timeAxis()->fps();
    const double framesPerPixel = timeAxis()->visibleSpan() / std::max(1, width());
    const double minFrames = 70.0 * framesPerPixel;  // labels at least ~70 px apart
    // Frame steps first, then seconds.
    for (double f : {1.0, 2.0, 4.0, 8.0, 16.0})
        if (f >= minFrames && f < fps * 0.5)
            return f;
    for (double s : {0.5, 1.0, 2.0, 5.0, 10.0, 15.0, 30.0, 60.0, 120.0, 300.0, 600.0})
        if (s * fps >= minFrames)
            return s * fps;
    return 1200.0 * fps;
}

void TimeRuler::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), palette().color(QPalette::Window));
    const TimeAxis* axis = timeAxis();
    const double step = tickStepFrames();
    const double fps = axis->fps();
    QColor tick = palette().color(QPalette::Text);
    tick.setAlpha(110);
    QFont f = font();
    f.setPointSizeF(f.pointSizeF() * 0.8);
    p.setFont(f);
    const bool frames = step < fps * 0.5;
    for (double t = std::floor(axis->visibleStart() / step) * step; t <= axis->visibleEnd();
         t += step) {
        const double x = std::floor(frameToX(t));
        p.fillRect(QRectF(x, height() - 6, 1, 6), tick);
        for (int minor = 1; minor < 4; ++minor)
            p.fillRect(QRectF(std::floor(frameToX(t + step * minor / 4.0)), height() - 3, 1, 3),
                       tick);
        QString label;
        if (frames) {
            label = QString::number(int(std::lround(t)));
        } else {
            const double seconds = t / fps;
            const int m = int(seconds / 60.0);
            const double s = seconds - m * 60;
            label = std::abs(s - std::round(s)) < 1e-6
                        ? QStringLiteral("%1:%2").arg(m).arg(int(std::round(s)), 2, 10,
                                                             QLatin1Char('0'))
                        : QStringLiteral("%1:%2").arg(m).arg(s, 4, 'f', 1, QLatin1Char('0'));
        }
        p.setPen(palette().color(QPalette::Text));
        p.drawText(QRectF(x + 3, 0, 80, height() - 5), Qt::AlignLeft | Qt::AlignVCenter, label);
    }
    p.fillRect(QRectF(0, height() - 1, width(), 1), tick);
    paintOverlay(p);
}

void TimeRuler::mousePressEvent(QMouseEvent* event) {
    if (event->button() != Qt::LeftButton) {
        TimelineRow::mousePressEvent(event);
        return;
    }
    m_lastSeek = frameAtX(event->position().x());
    Q_EMIT seekRequested(m_lastSeek);
    event->accept();
}

void TimeRuler::mouseMoveEvent(QMouseEvent* event) {
    if (event->buttons() & Qt::LeftButton) {
        const int frame = frameAtX(event->position().x());
        if (frame != m_lastSeek) {
            m_lastSeek = frame;
            Q_EMIT seekRequested(frame);
        }
        event->accept();
        return;
    }
    TimelineRow::mouseMoveEvent(event);
}

}  // namespace ls::widgets
