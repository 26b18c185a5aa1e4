#include "widgets/timeline/probabilityheatmap.h"

#include <QHelpEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QToolTip>

#include <algorithm>
#include <cmath>
#include <map>

#include "widgets/common/codepalette.h"
#include "widgets/common/timeaxis.h"

namespace ls::widgets {

ProbabilityHeatmap::ProbabilityHeatmap(TimeAxis* axis, QWidget* parent)
    : TimelineRow(axis, parent) {
    setAttribute(Qt::WA_OpaquePaintEvent);
    setMouseTracking(true);
}

void ProbabilityHeatmap::setData(WindowAlternatives alternatives, std::vector<int> chosenCodes) {
    m_alternatives = std::move(alternatives);
    m_chosen = std::move(chosenCodes);
    rebuildRows();
    update();
}

void ProbabilityHeatmap::setMaxRows(int rows) {
    m_maxRows = std::max(1, rows);
    rebuildRows();
    update();
}

void ProbabilityHeatmap::rebuildRows() {
    std::map<int, double> total;
    for (const auto& window : m_alternatives)
        for (const TokenAlternative& a : window)
            if (a.code >= 0)
                total[a.code] += a.probability;
    std::vector<std::pair<int, double>> ranked(total.begin(), total.end());
    // Most prominent first; ties by code id so the order is deterministic.
    std::stable_sort(ranked.begin(), ranked.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    m_rowCodes.clear();
    for (size_t i = 0; i < ranked.size() && int(i) < m_maxRows; ++i)
        m_rowCodes.push_back(ranked[i].first);
}

float ProbabilityHeatmap::probability(int window, int code) const {
    if (window < 0 || window >= int(m_alternatives.size()))
        return 0.0f;
    for (const TokenAlternative& a : m_alternatives[size_t(window)])
        if (a.code == code)
            return a.probability;
    return 0.0f;
}

double ProbabilityHeatmap::rowHeight() const {
    return m_rowCodes.empty() ? height() : double(height()) / double(m_rowCodes.size());
}

std::pair<int, int> ProbabilityHeatmap::cellAt(QPointF pos) const {
    const double frame = timeAxis()->xToFrame(pos.x(), width());
    if (frame < 0 || m_rowCodes.empty())
        return {-1, -1};
    const int window = int(std::floor(frame / timeAxis()->windowFrames()));
    const int row = int(std::floor(pos.y() / rowHeight()));
    if (window >= int(m_alternatives.size()) || row < 0 || row >= int(m_rowCodes.size()))
        return {-1, -1};
    return {window, m_rowCodes[size_t(row)]};
}

void ProbabilityHeatmap::paintEvent(QPaintEvent* event) {
    QPainter p(this);
    p.fillRect(event->rect(), palette().color(QPalette::Base));
    const TimeAxis* axis = timeAxis();
    const int w = axis->windowFrames();
    const double rh = rowHeight();
    const int windows = int(m_alternatives.size());
    if (windows > 0 && !m_rowCodes.empty()) {
        const double first = std::max(0.0, axis->xToFrame(event->rect().left() - 2, width()));
        const double last = axis->xToFrame(event->rect().right() + 2, width());
        const int k0 = int(first) / w;
        const int k1 = std::min(windows - 1, int(std::ceil(last)) / w);
        for (int k = k0; k <= k1; ++k) {
            const double x0 = std::floor(frameToX(double(k) * w));
            const double x1 = std::floor(frameToX(double(k + 1) * w));
            const int chosen = k < int(m_chosen.size()) ? m_chosen[size_t(k)] : -1;
            for (size_t row = 0; row < m_rowCodes.size(); ++row) {
                const int code = m_rowCodes[row];
                const QRectF cell(x0, std::floor(row * rh), std::max(1.0, x1 - x0),
                                  std::floor((row + 1) * rh) - std::floor(row * rh));
                p.fillRect(cell, heatColour(probability(k, code)));
                if (code == chosen && cell.width() >= 3) {
                    const double d = std::min(cell.width(), cell.height()) * 0.4;
                    p.fillRect(QRectF(cell.center().x() - d / 2, cell.center().y() - d / 2, d, d),
                               QColor(0xf4, 0xf4, 0xf5));
                }
            }
            if (axis->isWindowSelected(k)) {
                QColor sel = accentColour();
                p.setPen(QPen(sel, 2));
                p.setBrush(Qt::NoBrush);
                p.drawRect(QRectF(x0 + 1, 1, x1 - x0 - 2, height() - 2));
            }
        }
        // Row labels at the left edge: swatch + id on a translucent plate.
        QFont f = font();
        f.setPointSizeF(std::max(6.0, std::min(f.pointSizeF() * 0.8, rh * 0.62)));
        p.setFont(f);
        const QFontMetrics fm(f);
        if (rh >= 8) {  // smaller rows leave the ids to the tooltip
            for (size_t row = 0; row < m_rowCodes.size(); ++row) {
                const int code = m_rowCodes[row];
                const QString text = QString::number(code);
                const QRectF plate(0, row * rh, rh + fm.horizontalAdvance(text) + 6, rh);
                p.fillRect(plate, QColor(0x1f, 0x21, 0x24, 200));
                p.fillRect(QRectF(2, row * rh + 1.5, rh - 3, rh - 3), codeColour(code));
                p.setPen(palette().color(QPalette::Text));
                p.drawText(plate.adjusted(rh + 1, 0, 0, 0), Qt::AlignVCenter | Qt::AlignLeft, text);
            }
        }
    }
    paintOverlay(p);
}

bool ProbabilityHeatmap::event(QEvent* e) {
    if (e->type() == QEvent::ToolTip) {
        auto* help = static_cast<QHelpEvent*>(e);
        const auto [window, code] = cellAt(help->pos());
        if (window < 0) {
            QToolTip::hideText();
        } else {
            QToolTip::showText(help->globalPos(),
                               tr("window %1 &middot; <span style='color:%2'>&#9632;</span> code "
                                  "%3 &middot; p = %4")
                                   .arg(window)
                                   .arg(codeColour(code).name())
                                   .arg(code)
                                   .arg(double(probability(window, code)), 0, 'f', 3),
                               this);
        }
        return true;
    }
    return TimelineRow::event(e);
}

void ProbabilityHeatmap::mousePressEvent(QMouseEvent* event) {
    if (event->button() != Qt::LeftButton) {
        TimelineRow::mousePressEvent(event);
        return;
    }
    const auto [window, code] = cellAt(event->position());
    TimeAxis* axis = timeAxis();
    const QList<int> before = axis->selectedWindows();
    if (window >= 0) {
        axis->setSelectionAnchor(window);
        axis->setSelectedWindows({window});
    } else {
        axis->clearSelection();
    }
    if (axis->selectedWindows() != before)
        Q_EMIT windowsSelected(axis->selectedWindows());
    event->accept();
}

void ProbabilityHeatmap::mouseDoubleClickEvent(QMouseEvent* event) {
    const auto [window, code] = cellAt(event->position());
    if (event->button() == Qt::LeftButton && window >= 0) {
        Q_EMIT setTokenRequested(window, code);
        event->accept();
        return;
    }
    TimelineRow::mouseDoubleClickEvent(event);
}

}  // namespace ls::widgets
