#include "widgets/codebook/codemapview.h"

#include <QHelpEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QToolTip>

#include <algorithm>
#include <cmath>

#include "widgets/common/codepalette.h"

namespace ls::widgets {

CodeMapView::CodeMapView(QWidget* parent) : QWidget(parent) {
    setMouseTracking(true);
}

void CodeMapView::setEntries(const std::vector<CodebookEntry>* entries) {
    m_entries = entries;
    update();
}

void CodeMapView::setSelectedCode(int code) {
    m_selected = code;
    update();
}

QPointF CodeMapView::dotPosition(int code) const {
    if (!m_entries || m_entries->empty())
        return {};
    double minX = 1e300, maxX = -1e300, minY = 1e300, maxY = -1e300;
    const CodebookEntry* hit = nullptr;
    for (const CodebookEntry& e : *m_entries) {
        minX = std::min(minX, e.mapPosition.x());
        maxX = std::max(maxX, e.mapPosition.x());
        minY = std::min(minY, e.mapPosition.y());
        maxY = std::max(maxY, e.mapPosition.y());
        if (e.code == code)
            hit = &e;
    }
    if (!hit)
        return {};
    const double margin = 14;
    const double span = std::max({maxX - minX, maxY - minY, 1e-9});
    const double side = std::max(1.0, std::min(width(), height()) - 2 * margin);
    const double cx = 0.5 * (minX + maxX), cy = 0.5 * (minY + maxY);
    return {width() / 2.0 + (hit->mapPosition.x() - cx) / span * side,
            height() / 2.0 - (hit->mapPosition.y() - cy) / span * side};
}

int CodeMapView::codeAt(QPointF pos) const {
    if (!m_entries)
        return -1;
    int best = -1;
    double bestDistance = 8.0 * 8.0;
    for (const CodebookEntry& e : *m_entries) {
        const QPointF d = dotPosition(e.code) - pos;
        const double dd = d.x() * d.x() + d.y() * d.y();
        if (dd <= bestDistance) {
            bestDistance = dd;
            best = e.code;
        }
    }
    return best;
}

void CodeMapView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(rect(), palette().color(QPalette::Base));
    p.setPen(palette().color(QPalette::Mid));
    p.drawText(rect().adjusted(6, 4, -6, -4), Qt::AlignTop | Qt::AlignLeft,
               tr("PCA of code vectors"));
    if (!m_entries)
        return;
    const int codes = std::max<int>(1, int(m_entries->size()));
    for (const CodebookEntry& e : *m_entries) {
        const QPointF at = dotPosition(e.code);
        const double r = 2.5 + 9.0 * std::sqrt(std::min(1.0, e.encodedShare * codes / 6.0));
        if (e.encodedShare <= 0 && e.predictedShare <= 0) {
            p.setPen(QPen(codeColour(e.code), 1));
            p.setBrush(Qt::NoBrush);
        } else {
            p.setPen(Qt::NoPen);
            p.setBrush(codeColour(e.code));
        }
        p.drawEllipse(at, r, r);
    }
    if (m_selected >= 0) {
        const QPointF at = dotPosition(m_selected);
        p.setPen(QPen(palette().color(QPalette::Highlight), 2));
        p.setBrush(Qt::NoBrush);
        p.drawEllipse(at, 12, 12);
        p.setPen(palette().color(QPalette::Text));
        p.drawText(at + QPointF(14, -8), QString::number(m_selected));
    }
}

void CodeMapView::mousePressEvent(QMouseEvent* event) {
    const int code = codeAt(event->position());
    if (event->button() == Qt::LeftButton && code >= 0)
        Q_EMIT codeClicked(code);
}

bool CodeMapView::event(QEvent* event) {
    if (event->type() == QEvent::ToolTip) {
        auto* help = static_cast<QHelpEvent*>(event);
        const int code = codeAt(help->pos());
        if (code >= 0 && m_entries)
            for (const CodebookEntry& e : *m_entries)
                if (e.code == code) {
                    QToolTip::showText(help->globalPos(),
                                       QString("code %1: %2").arg(code).arg(e.label), this);
                    return true;
                }
        QToolTip::hideText();
        event->ignore();
        return true;
    }
    return QWidget::event(event);
}

}  // namespace ls::widgets
