#include "widgets/codebook/codebookgrid.h"

#include <QApplication>
#include <QDrag>
#include <QMimeData>
#include <QMouseEvent>
#include <QPainter>

#include <algorithm>

#include "widgets/common/codepalette.h"

namespace ls::widgets {

namespace {
constexpr int kStrip = 16;  // code id + label strip over the thumbnail
constexpr int kBar = 4;     // usage bar under it
constexpr int kGap = 4;
}  // namespace

CodebookGrid::CodebookGrid(QWidget* parent) : QWidget(parent) {
    setMouseTracking(true);
    setAttribute(Qt::WA_OpaquePaintEvent);
    QSizePolicy policy(QSizePolicy::Expanding, QSizePolicy::Preferred);
    policy.setHeightForWidth(true);
    setSizePolicy(policy);
    m_animation.setInterval(125);
    connect(&m_animation, &QTimer::timeout, this, [this] {
        const CodebookEntry* e = entryFor(m_hovered);
        if (!e || e->frames.size() < 2)
            return;
        m_frame = (m_frame + 1) % int(e->frames.size());
        update(cellRect(m_hovered));
    });
}

void CodebookGrid::setEntries(const std::vector<CodebookEntry>* entries, std::vector<int> order) {
    m_entries = entries;
    m_order = std::move(order);
    setHovered(-1);
    updateGeometry();
    update();
}

void CodebookGrid::setSelectedCode(int code) {
    if (code == m_selected)
        return;
    m_selected = code;
    update();
}

QMimeData* CodebookGrid::mimeDataForCode(int code) {
    auto* mime = new QMimeData;
    mime->setData(kCodeMimeType, QByteArray::number(code));
    mime->setText(QString::number(code));
    return mime;
}

void CodebookGrid::setCellSize(QSize size) {
    m_cell = size;
    updateGeometry();
    update();
}

int CodebookGrid::columns() const {
    return std::max(1, (width() - kGap) / (m_cell.width() + kGap));
}

int CodebookGrid::heightForWidth(int w) const {
    const int cols = std::max(1, (w - kGap) / (m_cell.width() + kGap));
    const int rows = (int(m_order.size()) + cols - 1) / cols;
    return kGap + rows * (m_cell.height() + kGap);
}

QSize CodebookGrid::sizeHint() const {
    const int w = kGap + 6 * (m_cell.width() + kGap);
    return {w, heightForWidth(w)};
}

const CodebookEntry* CodebookGrid::entryFor(int code) const {
    if (!m_entries || code < 0)
        return nullptr;
    for (const CodebookEntry& e : *m_entries)
        if (e.code == code)
            return &e;
    return nullptr;
}

QRect CodebookGrid::cellRect(int code) const {
    const auto it = std::find_if(m_order.begin(), m_order.end(), [&](int i) {
        return m_entries && size_t(i) < m_entries->size() && (*m_entries)[size_t(i)].code == code;
    });
    if (it == m_order.end())
        return {};
    const int index = int(it - m_order.begin()), cols = columns();
    return {kGap + (index % cols) * (m_cell.width() + kGap),
            kGap + (index / cols) * (m_cell.height() + kGap), m_cell.width(), m_cell.height()};
}

int CodebookGrid::codeAt(QPoint pos) const {
    if (!m_entries || pos.x() < kGap || pos.y() < kGap)
        return -1;
    const int col = (pos.x() - kGap) / (m_cell.width() + kGap);
    const int row = (pos.y() - kGap) / (m_cell.height() + kGap);
    if (col >= columns())
        return -1;
    const int index = row * columns() + col;
    if (index < 0 || index >= int(m_order.size()))
        return -1;
    const QRect r = cellRect((*m_entries)[size_t(m_order[size_t(index)])].code);
    return r.contains(pos) ? (*m_entries)[size_t(m_order[size_t(index)])].code : -1;
}

int CodebookGrid::shownFrame(int code) const {
    return code == m_hovered ? m_frame : 0;
}

void CodebookGrid::setHovered(int code) {
    if (code == m_hovered)
        return;
    const int old = m_hovered;
    m_hovered = code;
    m_frame = 0;
    if (code >= 0)
        m_animation.start();
    else
        m_animation.stop();
    if (old >= 0)
        update(cellRect(old));
    if (code >= 0)
        update(cellRect(code));
}

void CodebookGrid::paintEvent(QPaintEvent* event) {
    QPainter p(this);
    p.fillRect(event->rect(), palette().color(QPalette::Base));
    if (!m_entries)
        return;
    QFont small = font();
    small.setPointSizeF(std::max(6.0, small.pointSizeF() * 0.8));
    p.setFont(small);
    const QColor accent = palette().color(QPalette::Highlight);
    for (int index : m_order) {
        const CodebookEntry& e = (*m_entries)[size_t(index)];
        const QRect cell = cellRect(e.code);
        if (!cell.intersects(event->rect()))
            continue;
        const bool dead = e.encodedShare <= 0 && e.predictedShare <= 0;
        const QRect strip(cell.left(), cell.top(), cell.width(), kStrip);
        const QRect picture(cell.left(), strip.bottom() + 1, cell.width(),
                            cell.height() - kStrip - kBar);
        p.fillRect(strip, codeColour(e.code));
        p.setPen(codeTextColour(e.code));
        const QRect textRect = strip.adjusted(3, 0, -2, 0);
        p.drawText(textRect, Qt::AlignVCenter | Qt::AlignLeft,
                   p.fontMetrics().elidedText(QString::number(e.code) + "  " + e.label,
                                              Qt::ElideRight, textRect.width()));
        p.fillRect(picture, palette().color(QPalette::Window).darker(140));
        if (!e.frames.empty()) {
            const int f = std::clamp(shownFrame(e.code), 0, int(e.frames.size()) - 1);
            const QImage& img = e.frames[size_t(f)];
            const QSize s = img.size().scaled(picture.size(), Qt::KeepAspectRatio);
            const QRect target(picture.center().x() - s.width() / 2 + 1,
                               picture.center().y() - s.height() / 2 + 1, s.width(), s.height());
            p.drawImage(target, img);
        }
        if (dead)
            p.fillRect(picture, QColor(0, 0, 0, 140));
        // Usage bar: encoded share, scaled so that 4 / K fills the cell.
        const int codes = std::max<int>(1, int(m_entries->size()));
        const double full = 4.0 / codes;
        const QRect bar(cell.left(), cell.bottom() - kBar + 1, cell.width(), kBar);
        p.fillRect(bar, palette().color(QPalette::Window).darker(170));
        p.fillRect(QRect(bar.left(), bar.top(),
                         int(bar.width() * std::min(1.0, e.encodedShare / full)), kBar),
                   QColor(92, 160, 230));
        if (e.code == m_selected || e.code == m_hovered) {
            p.setPen(QPen(e.code == m_selected ? accent : accent.lighter(130),
                          e.code == m_selected ? 3 : 1));
            p.setBrush(Qt::NoBrush);
            p.drawRect(cell.adjusted(1, 1, -1, -1));
        }
    }
}

void CodebookGrid::mousePressEvent(QMouseEvent* event) {
    if (event->button() == Qt::LeftButton) {
        m_pressedCode = codeAt(event->position().toPoint());
        m_pressPos = event->position().toPoint();
    }
}

void CodebookGrid::mouseMoveEvent(QMouseEvent* event) {
    const QPoint pos = event->position().toPoint();
    if ((event->buttons() & Qt::LeftButton) && m_pressedCode >= 0 &&
        (pos - m_pressPos).manhattanLength() >= QApplication::startDragDistance()) {
        const int code = m_pressedCode;
        m_pressedCode = -1;
        auto* drag = new QDrag(this);
        drag->setMimeData(mimeDataForCode(code));
        if (const CodebookEntry* e = entryFor(code); e && !e->frames.empty())
            drag->setPixmap(QPixmap::fromImage(
                e->frames.front().scaled(48, 48, Qt::KeepAspectRatio, Qt::SmoothTransformation)));
        drag->exec(Qt::CopyAction);
        return;
    }
    setHovered(codeAt(pos));
    if (const CodebookEntry* e = entryFor(m_hovered))
        setToolTip(QString("code %1: %2\nencoded %3%, predicted %4%")
                       .arg(e->code)
                       .arg(e->label)
                       .arg(100 * e->encodedShare, 0, 'f', 2)
                       .arg(100 * e->predictedShare, 0, 'f', 2));
    else
        setToolTip({});
}

void CodebookGrid::mouseReleaseEvent(QMouseEvent* event) {
    if (event->button() == Qt::LeftButton && m_pressedCode >= 0 &&
        codeAt(event->position().toPoint()) == m_pressedCode)
        Q_EMIT codeClicked(m_pressedCode);
    m_pressedCode = -1;
}

void CodebookGrid::leaveEvent(QEvent*) {
    setHovered(-1);
}

void CodebookGrid::resizeEvent(QResizeEvent*) {
    update();
}

}  // namespace ls::widgets
