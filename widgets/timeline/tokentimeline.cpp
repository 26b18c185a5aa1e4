#include "widgets/timeline/tokentimeline.h"

#include <QContextMenuEvent>
#include <QDragEnterEvent>
#include <QDragLeaveEvent>
#include <QDragMoveEvent>
#include <QDropEvent>
#include <QHelpEvent>
#include <QInputDialog>
#include <QMenu>
#include <QMimeData>
#include <QPainter>
#include <QPainterPath>
#include <QToolTip>

#include <algorithm>
#include <cmath>

#include "widgets/codebook/codebookentry.h"
#include "widgets/common/codepalette.h"
#include "widgets/common/timeaxis.h"

namespace ls::widgets {
namespace {

QList<int> rangeList(int a, int b) {
    QList<int> out;
    for (int k = std::min(a, b); k <= std::max(a, b); ++k)
        out.append(k);
    return out;
}

QIcon swatch(int code) {
    QPixmap pm(14, 14);
    pm.fill(codeColour(code));
    return QIcon(pm);
}

QString originName(TokenOrigin origin) {
    switch (origin) {
        case TokenOrigin::Sampled:
            return QObject::tr("sampled");
        case TokenOrigin::Take:
            return QObject::tr("take");
        case TokenOrigin::Manual:
            return QObject::tr("set by hand");
    }
    return {};
}

// A small push pin: round head, short needle, drawn with its tip at `tip`.
void drawPin(QPainter& p, QPointF tip, double size) {
    const QPointF head(tip.x() + size * 0.45, tip.y() - size * 0.75);
    p.setPen(QPen(QColor(0x14, 0x15, 0x17), 2.4, Qt::SolidLine, Qt::RoundCap));
    p.drawLine(tip, head);
    p.setPen(QPen(QColor(0xf4, 0xf4, 0xf5), 1.2, Qt::SolidLine, Qt::RoundCap));
    p.drawLine(tip, head);
    p.setPen(QPen(QColor(0x14, 0x15, 0x17), 1.2));
    p.setBrush(QColor(0xf4, 0xf4, 0xf5));
    p.drawEllipse(head, size * 0.3, size * 0.3);
}

}  // namespace

TokenTimeline::TokenTimeline(TimeAxis* axis, QWidget* parent) : TimelineRow(axis, parent) {
    setAttribute(Qt::WA_OpaquePaintEvent);
    setFocusPolicy(Qt::StrongFocus);
    setMouseTracking(true);
    setAcceptDrops(true);
}

void TokenTimeline::setTokens(std::vector<TokenEntry> tokens) {
    m_tokens = std::move(tokens);
    update();
}

void TokenTimeline::setToken(int window, const TokenEntry& entry) {
    if (window < 0 || window >= int(m_tokens.size()))
        return;
    m_tokens[size_t(window)] = entry;
    update(windowRect(window).toAlignedRect().adjusted(-2, 0, 2, 0));
}

void TokenTimeline::setAlternatives(WindowAlternatives alternatives) {
    m_alternatives = std::move(alternatives);
}

void TokenTimeline::setWindowAlternatives(int window, std::vector<TokenAlternative> alternatives) {
    if (window < 0)
        return;
    if (window >= int(m_alternatives.size()))
        m_alternatives.resize(size_t(window) + 1);
    m_alternatives[size_t(window)] = std::move(alternatives);
}

void TokenTimeline::setCodebookSize(int size) {
    m_codebookSize = std::max(1, size);
}

void TokenTimeline::setHighlightedCode(int code) {
    if (code == m_highlightCode)
        return;
    m_highlightCode = code;
    update();
}

namespace {

// The code a drag carries, or -1.
int draggedCode(const QMimeData* mime, int codebookSize) {
    if (!mime || !mime->hasFormat(kCodeMimeType))
        return -1;
    bool ok = false;
    const int code = mime->data(kCodeMimeType).toInt(&ok);
    return ok && code >= 0 && code < codebookSize ? code : -1;
}

}  // namespace

void TokenTimeline::dragEnterEvent(QDragEnterEvent* event) {
    if (draggedCode(event->mimeData(), m_codebookSize) >= 0)
        event->acceptProposedAction();
    else
        event->ignore();
}

void TokenTimeline::dragMoveEvent(QDragMoveEvent* event) {
    const int window = windowAtX(event->position().x());
    if (window != m_dropWindow) {
        m_dropWindow = window;
        update();
    }
    if (window >= 0 && draggedCode(event->mimeData(), m_codebookSize) >= 0)
        event->acceptProposedAction();
    else
        event->ignore();
}

void TokenTimeline::dragLeaveEvent(QDragLeaveEvent* event) {
    m_dropWindow = -1;
    update();
    event->accept();
}

void TokenTimeline::dropEvent(QDropEvent* event) {
    const int window = windowAtX(event->position().x());
    const int code = draggedCode(event->mimeData(), m_codebookSize);
    m_dropWindow = -1;
    update();
    if (window < 0 || code < 0) {
        event->ignore();
        return;
    }
    event->acceptProposedAction();
    Q_EMIT setTokenRequested(window, code);
}

int TokenTimeline::windowAtX(double x) const {
    const double frame = timeAxis()->xToFrame(x, width());
    if (frame < 0)
        return -1;
    const int window = int(std::floor(frame / timeAxis()->windowFrames()));
    return window < int(m_tokens.size()) ? window : -1;
}

QRectF TokenTimeline::windowRect(int window) const {
    const int w = timeAxis()->windowFrames();
    const double x0 = frameToX(double(window) * w), x1 = frameToX(double(window + 1) * w);
    return QRectF(x0, 0, x1 - x0, height());
}

QString TokenTimeline::toolTipText(int window) const {
    if (window < 0 || window >= int(m_tokens.size()))
        return {};
    const TokenEntry& t = m_tokens[size_t(window)];
    const int w = timeAxis()->windowFrames();
    QString text = tr("<b>window %1</b> &middot; frames %2&ndash;%3<br>")
                       .arg(window)
                       .arg(window * w)
                       .arg(window * w + w - 1);
    if (t.code < 0) {
        text += tr("not generated yet");
    } else {
        text +=
            tr("<span style='color:%1'>&#9632;</span> code <b>%2</b> &middot; p = %3 &middot; %4")
                .arg(codeColour(t.code).name())
                .arg(t.code)
                .arg(double(t.probability), 0, 'f', 2)
                .arg(originName(t.origin));
        if (t.pinned)
            text += tr(" &middot; <b>pinned</b>");
    }
    for (const AdjustedRange& a : m_adjusted)
        if (a.begin < window * w + w && a.end > window * w)
            text +=
                QStringLiteral("<br><span style='color:%1'>&#9644;</span> ").arg(a.colour.name()) +
                a.label;
    if (window < int(m_alternatives.size()) && !m_alternatives[size_t(window)].empty()) {
        text += tr("<br>alternatives:");
        for (const TokenAlternative& a : m_alternatives[size_t(window)]) {
            text += QStringLiteral("<br>&nbsp;<span style='color:%1'>&#9632;</span> %2%3 &nbsp;%4")
                        .arg(codeColour(a.code).name())
                        .arg(a.code)
                        .arg(a.code == t.code ? QStringLiteral(" (chosen)") : QString())
                        .arg(double(a.probability), 0, 'f', 2);
        }
    }
    return text;
}

QMenu* TokenTimeline::createContextMenu(int window) {
    auto* menu = new QMenu(this);
    const QList<int> sel = timeAxis()->selectedWindows();
    const bool any = !sel.isEmpty();
    QAction* resample = menu->addAction(tr("Resample"), this, &TokenTimeline::resampleSelection);
    resample->setShortcut(QKeySequence(Qt::Key_R));
    resample->setEnabled(any);
    bool allPinned = any;
    for (int k : sel)
        allPinned = allPinned && k < int(m_tokens.size()) && m_tokens[size_t(k)].pinned;
    QAction* pin = menu->addAction(allPinned ? tr("Unpin") : tr("Pin"), this,
                                   &TokenTimeline::togglePinSelection);
    pin->setShortcut(QKeySequence(Qt::Key_P));
    pin->setEnabled(any);
    QAction* takes = menu->addAction(tr("Takes..."), this, &TokenTimeline::openTakesForSelection);
    takes->setShortcut(QKeySequence(Qt::Key_T));
    takes->setEnabled(any);
    QAction* all = menu->addAction(tr("Resample All Unpinned"), this,
                                   [this]() { Q_EMIT resampleAllRequested(); });
    all->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_R));
    all->setEnabled(!m_tokens.empty());

    if (window >= 0 && window < int(m_tokens.size())) {
        QMenu* set = menu->addMenu(tr("Set Token of Window %1").arg(window));
        if (window < int(m_alternatives.size())) {
            for (const TokenAlternative& a : m_alternatives[size_t(window)]) {
                QAction* act = set->addAction(
                    swatch(a.code),
                    tr("%1  (p = %2)").arg(a.code).arg(double(a.probability), 0, 'f', 2), this,
                    [this, window, code = a.code]() { Q_EMIT setTokenRequested(window, code); });
                act->setData(a.code);
                act->setCheckable(true);
                act->setChecked(a.code == m_tokens[size_t(window)].code);
            }
            if (!set->isEmpty())
                set->addSeparator();
        }
        set->addAction(tr("Other Code..."), this, [this, window]() {
            bool ok = false;
            const int current = std::max(0, m_tokens[size_t(window)].code);
            const int code = QInputDialog::getInt(
                this, tr("Set token"),
                tr("Code for window %1 (0-%2):").arg(window).arg(m_codebookSize - 1), current, 0,
                m_codebookSize - 1, 1, &ok);
            if (ok)
                Q_EMIT setTokenRequested(window, code);
        });
    }
    return menu;
}

void TokenTimeline::resampleSelection() {
    if (!timeAxis()->selectedWindows().isEmpty())
        Q_EMIT resampleRequested(timeAxis()->selectedWindows());
}

void TokenTimeline::togglePinSelection() {
    const QList<int> sel = timeAxis()->selectedWindows();
    if (sel.isEmpty())
        return;
    bool allPinned = true;
    for (int k : sel)
        allPinned = allPinned && k < int(m_tokens.size()) && m_tokens[size_t(k)].pinned;
    Q_EMIT pinToggled(sel, !allPinned);
}

void TokenTimeline::openTakesForSelection() {
    if (!timeAxis()->selectedWindows().isEmpty())
        Q_EMIT takesRequested(timeAxis()->selectedWindows().first());
}

void TokenTimeline::select(QList<int> windows) {
    TimeAxis* axis = timeAxis();
    const QList<int> before = axis->selectedWindows();
    axis->setSelectedWindows(std::move(windows));
    if (axis->selectedWindows() != before)
        Q_EMIT windowsSelected(axis->selectedWindows());
}

void TokenTimeline::paintBlock(QPainter& p, int window) const {
    const TokenEntry& t = m_tokens[size_t(window)];
    const QRectF full = windowRect(window);
    const bool gap = full.width() >= 6;
    const QRectF r = gap ? full.adjusted(1, 2, -1, -2) : full.adjusted(0, 2, 0, -2);
    const QColor fill = codeColour(t.code);
    p.fillRect(r, fill);

    // Probability bar along the bottom: dark track, light bar.
    const double barH = std::clamp(r.height() * 0.16, 3.0, 6.0);
    const QRectF track(r.left(), r.bottom() - barH, r.width(), barH);
    p.fillRect(track, QColor(0, 0, 0, 110));
    if (t.code >= 0)
        p.fillRect(QRectF(track.left(), track.top(),
                          track.width() * std::clamp(double(t.probability), 0.0, 1.0), barH),
                   QColor(0xf4, 0xf4, 0xf5, 230));

    const bool selected = timeAxis()->isWindowSelected(window);
    if (t.pinned) {
        // The locked outline: a light double line inside the block.
        p.setBrush(Qt::NoBrush);
        p.setPen(QPen(QColor(0x14, 0x15, 0x17), 1));
        p.drawRect(r.adjusted(2.5, 2.5, -2.5, -2.5 - barH));
        p.setPen(QPen(QColor(0xf4, 0xf4, 0xf5), 2));
        p.drawRect(r.adjusted(1, 1, -1, -1));
    }
    if (t.code >= 0 && t.code == m_highlightCode) {
        // The dock's selected code: a light bar along the top of each window using it.
        p.fillRect(QRectF(r.left(), r.top(), r.width(), std::min(3.0, r.height() / 6)),
                   QColor(0xf4, 0xf4, 0xf5));
        p.setBrush(Qt::NoBrush);
        p.setPen(QPen(QColor(0xf4, 0xf4, 0xf5, 200), 1, Qt::DotLine));
        p.drawRect(r.adjusted(0.5, 0.5, -0.5, -0.5));
    }
    if (selected || window == m_dropWindow) {
        p.setBrush(Qt::NoBrush);
        p.setPen(QPen(accentColour(), window == m_dropWindow ? 3 : 2));
        p.drawRect(full.adjusted(1, 1, -1, -1));
    }

    const QRectF label = r.adjusted(1, 1, -1, -barH);
    const QString text = t.code >= 0 ? QString::number(t.code) : QStringLiteral("-");
    const double pinSpace = t.pinned && r.width() >= 14 ? 8.0 : 0.0;
    // The label in the row font, else in the smaller one, else none (the tooltip has it).
    const QFont normal = p.font();
    for (const QFont& f : {normal, m_smallFont}) {
        if (QFontMetricsF(f).horizontalAdvance(text) + pinSpace <= label.width()) {
            p.setFont(f);
            p.setPen(codeTextColour(t.code));
            p.drawText(label.adjusted(0, 0, -pinSpace, 0), Qt::AlignCenter, text);
            break;
        }
    }
    p.setFont(normal);
    if (t.pinned && r.width() >= 14)
        drawPin(p, QPointF(r.right() - 10, r.top() + 12), 10.0);
}

void TokenTimeline::setAdjustedRanges(std::vector<AdjustedRange> ranges) {
    m_adjusted = std::move(ranges);
    update();
}

void TokenTimeline::paintEvent(QPaintEvent* event) {
    QPainter p(this);
    p.fillRect(event->rect(), palette().color(QPalette::Base));
    QFont f = font();
    f.setPointSizeF(f.pointSizeF() * 0.9);
    f.setBold(true);
    p.setFont(f);
    m_smallFont = f;
    m_smallFont.setPointSizeF(f.pointSizeF() * 0.78);
    m_smallFont.setBold(false);
    p.setRenderHint(QPainter::Antialiasing, false);
    if (!m_tokens.empty()) {
        const int w = timeAxis()->windowFrames();
        const double first = std::max(0.0, timeAxis()->xToFrame(event->rect().left() - 2, width()));
        const double last = timeAxis()->xToFrame(event->rect().right() + 2, width());
        const int k0 = int(first) / w;
        const int k1 = std::min(int(m_tokens.size()) - 1, int(std::ceil(last)) / w);
        for (int k = k0; k <= k1; ++k)
            paintBlock(p, k);
    }
    // Adjusted ranges: bands along the top, one lane per colour.
    std::vector<QRgb> lanes;
    for (const AdjustedRange& a : m_adjusted) {
        auto lane = std::find(lanes.begin(), lanes.end(), a.colour.rgb());
        if (lane == lanes.end())
            lane = lanes.insert(lanes.end(), a.colour.rgb());
        const double x0 = timeAxis()->frameToX(a.begin, width());
        const double x1 = timeAxis()->frameToX(a.end, width());
        if (x1 < event->rect().left() || x0 > event->rect().right())
            continue;
        const double y = 4.0 * double(lane - lanes.begin());
        p.fillRect(QRectF(x0, y, std::max(x1 - x0, 1.0), 4), a.colour);
    }
    paintOverlay(p);
}

bool TokenTimeline::event(QEvent* e) {
    if (e->type() == QEvent::ToolTip) {
        auto* help = static_cast<QHelpEvent*>(e);
        const int window = windowAtX(help->pos().x());
        const QString text = toolTipText(window);
        if (text.isEmpty())
            QToolTip::hideText();
        else
            QToolTip::showText(help->globalPos(), text, this, windowRect(window).toAlignedRect());
        return true;
    }
    return TimelineRow::event(e);
}

void TokenTimeline::mousePressEvent(QMouseEvent* event) {
    setFocus(Qt::MouseFocusReason);
    const int window = windowAtX(event->position().x());
    TimeAxis* axis = timeAxis();
    if (event->button() == Qt::RightButton) {
        if (window >= 0 && !axis->isWindowSelected(window)) {
            axis->setSelectionAnchor(window);
            select({window});
        }
        event->accept();
        return;
    }
    if (event->button() != Qt::LeftButton) {
        TimelineRow::mousePressEvent(event);
        return;
    }
    event->accept();
    if (window < 0) {
        m_dragOrigin = -1;
        select({});
        return;
    }
    if (event->modifiers() & Qt::ShiftModifier) {
        const int anchor = axis->selectionAnchor() >= 0 ? axis->selectionAnchor() : window;
        axis->setSelectionAnchor(anchor);
        m_dragOrigin = anchor;
        select(rangeList(anchor, window));
    } else if (event->modifiers() & Qt::ControlModifier) {
        QList<int> sel = axis->selectedWindows();
        if (sel.contains(window))
            sel.removeAll(window);
        else
            sel.append(window);
        axis->setSelectionAnchor(window);
        m_dragOrigin = -1;
        select(sel);
    } else {
        axis->setSelectionAnchor(window);
        m_dragOrigin = window;
        select({window});
    }
}

void TokenTimeline::mouseMoveEvent(QMouseEvent* event) {
    if (m_dragOrigin >= 0 && (event->buttons() & Qt::LeftButton)) {
        int window = windowAtX(event->position().x());
        if (window < 0)
            window = event->position().x() < 0 ? 0 : int(m_tokens.size()) - 1;
        select(rangeList(m_dragOrigin, window));
        event->accept();
        return;
    }
    TimelineRow::mouseMoveEvent(event);
}

void TokenTimeline::mouseReleaseEvent(QMouseEvent* event) {
    if (event->button() == Qt::LeftButton)
        m_dragOrigin = -1;
    TimelineRow::mouseReleaseEvent(event);
}

void TokenTimeline::mouseDoubleClickEvent(QMouseEvent* event) {
    const int window = windowAtX(event->position().x());
    if (event->button() == Qt::LeftButton && window >= 0) {
        Q_EMIT seekRequested(window * timeAxis()->windowFrames());
        event->accept();
        return;
    }
    TimelineRow::mouseDoubleClickEvent(event);
}

void TokenTimeline::keyPressEvent(QKeyEvent* event) {
    const auto mods = event->modifiers() & ~Qt::KeypadModifier;
    if (event->key() == Qt::Key_R && mods == Qt::ControlModifier) {
        if (!m_tokens.empty())
            Q_EMIT resampleAllRequested();
    } else if (event->key() == Qt::Key_R && mods == Qt::NoModifier) {
        resampleSelection();
    } else if (event->key() == Qt::Key_P && mods == Qt::NoModifier) {
        togglePinSelection();
    } else if (event->key() == Qt::Key_T && mods == Qt::NoModifier) {
        openTakesForSelection();
    } else {
        TimelineRow::keyPressEvent(event);
        return;
    }
    event->accept();
}

void TokenTimeline::contextMenuEvent(QContextMenuEvent* event) {
    const int window = windowAtX(event->pos().x());
    if (window >= 0 && !timeAxis()->isWindowSelected(window)) {
        timeAxis()->setSelectionAnchor(window);
        select({window});
    }
    QMenu* menu = createContextMenu(window);
    menu->setAttribute(Qt::WA_DeleteOnClose);
    menu->popup(event->globalPos());
    event->accept();
}

}  // namespace ls::widgets
