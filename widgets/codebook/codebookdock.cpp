#include "widgets/codebook/codebookdock.h"

#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QResizeEvent>
#include <QScrollArea>
#include <QSplitter>
#include <QToolButton>
#include <QVBoxLayout>

#include <algorithm>
#include <numeric>

#include "widgets/codebook/codebookgrid.h"
#include "widgets/codebook/codemapview.h"

namespace ls::widgets {

CodebookDock::CodebookDock(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);
    auto* top = new QHBoxLayout;
    m_caption = new QLabel(this);
    m_caption->setWordWrap(true);
    m_caption->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
    top->addWidget(m_caption, 1);
    top->addWidget(new QLabel(tr("Sort by"), this));
    m_sortBox = new QComboBox(this);
    top->addWidget(m_sortBox);
    m_orderButton = new QToolButton(this);
    m_orderButton->setText(QStringLiteral("\u2191"));
    m_orderButton->setToolTip(tr("Ascending / descending"));
    top->addWidget(m_orderButton);
    layout->addLayout(top);

    auto* splitter = m_splitter = new QSplitter(Qt::Horizontal, this);
    auto* scroll = new QScrollArea(splitter);
    m_grid = new CodebookGrid;
    scroll->setWidget(m_grid);
    scroll->setWidgetResizable(true);
    scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    auto* side = new QWidget(splitter);
    auto* sideLayout = new QVBoxLayout(side);
    sideLayout->setContentsMargins(0, 0, 0, 0);
    m_map = new CodeMapView(side);
    sideLayout->addWidget(m_map, 1);
    m_details = new QLabel(side);
    m_details->setWordWrap(true);
    m_details->setTextFormat(Qt::RichText);
    m_details->setAlignment(Qt::AlignTop | Qt::AlignLeft);
    m_details->setMinimumHeight(90);
    sideLayout->addWidget(m_details);
    splitter->addWidget(scroll);
    splitter->addWidget(side);
    splitter->setStretchFactor(0, 3);
    splitter->setStretchFactor(1, 2);
    layout->addWidget(splitter, 1);

    connect(m_splitter, &QSplitter::splitterMoved, this, [this]() { m_userSplit = true; });
    rebuildSortBox();
    connect(m_sortBox, &QComboBox::activated, this,
            [this](int index) { sortBy(index, m_sortOrder); });
    connect(m_orderButton, &QToolButton::clicked, this, [this] {
        sortBy(m_sortKey,
               m_sortOrder == Qt::AscendingOrder ? Qt::DescendingOrder : Qt::AscendingOrder);
    });
    connect(m_grid, &CodebookGrid::codeClicked, this, &CodebookDock::select);
    connect(m_map, &CodeMapView::codeClicked, this, &CodebookDock::select);
}

CodebookDock::~CodebookDock() = default;

void CodebookDock::resizeEvent(QResizeEvent* event) {
    QWidget::resizeEvent(event);
    const Qt::Orientation want = width() < 560 ? Qt::Vertical : Qt::Horizontal;
    if (m_splitter->orientation() != want) {
        m_splitter->setOrientation(want);
        m_userSplit = false;
    }
    if (!m_userSplit) {
        // Grid 60 %, map and details 40 %, until the user drags the handle.
        const QSize inner = event->size() - QSize(8, 8 + m_caption->sizeHint().height());
        const int extent = want == Qt::Vertical ? inner.height() : inner.width();
        m_splitter->setSizes({extent * 3 / 5, extent - extent * 3 / 5});
    }
}

void CodebookDock::rebuildSortBox() {
    m_sortBox->clear();
    m_sortBox->addItems({tr("Code"), tr("Usage (encoded)"), tr("Usage (predicted)"), tr("Label")});
    m_sortBox->addItems(m_columns);
    m_sortBox->setCurrentIndex(std::clamp(m_sortKey, 0, m_sortBox->count() - 1));
}

void CodebookDock::setSummaryColumns(const QStringList& names) {
    m_columns = names;
    if (m_sortKey >= FirstSummaryColumn + m_columns.size())
        m_sortKey = ByCode;
    rebuildSortBox();
    resort();
}

void CodebookDock::setEntries(std::vector<CodebookEntry> entries) {
    m_entries = std::move(entries);
    m_map->setEntries(&m_entries);
    resort();
    updateDetails();
}

void CodebookDock::setCaption(const QString& caption) {
    m_caption->setText(caption);
}

void CodebookDock::sortBy(int key, Qt::SortOrder order) {
    m_sortKey = std::clamp(key, 0, int(FirstSummaryColumn + m_columns.size()) - 1);
    m_sortOrder = order;
    m_sortBox->setCurrentIndex(m_sortKey);
    m_orderButton->setText(order == Qt::AscendingOrder ? QStringLiteral("\u2191")
                                                       : QStringLiteral("\u2193"));
    resort();
}

void CodebookDock::resort() {
    std::vector<int> order(m_entries.size());
    std::iota(order.begin(), order.end(), 0);
    auto value = [this](const CodebookEntry& e) -> double {
        switch (m_sortKey) {
            case ByCode:
                return e.code;
            case ByEncodedUsage:
                return e.encodedShare;
            case ByPredictedUsage:
                return e.predictedShare;
            default: {
                const size_t column = size_t(m_sortKey - FirstSummaryColumn);
                return column < e.values.size() ? e.values[column] : 0.0;
            }
        }
    };
    const bool ascending = m_sortOrder == Qt::AscendingOrder;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        const CodebookEntry& x = m_entries[size_t(a)];
        const CodebookEntry& y = m_entries[size_t(b)];
        if (m_sortKey == ByLabel) {
            const int c = QString::compare(x.label, y.label);
            if (c != 0)
                return ascending ? c < 0 : c > 0;
        } else {
            const double vx = value(x), vy = value(y);
            if (vx != vy)
                return ascending ? vx < vy : vx > vy;
        }
        return x.code < y.code;  // ties: by code id, whatever the order
    });
    m_order.clear();
    for (int i : order)
        m_order.push_back(m_entries[size_t(i)].code);
    m_grid->setEntries(&m_entries, order);
}

void CodebookDock::setSelectedCode(int code) {
    m_selected = code;
    m_occurrences = -1;
    m_grid->setSelectedCode(code);
    m_map->setSelectedCode(code);
    updateDetails();
}

void CodebookDock::setOccurrences(int windows) {
    m_occurrences = windows;
    updateDetails();
}

void CodebookDock::select(int code) {
    setSelectedCode(code);
    Q_EMIT codePreviewRequested(code);
}

void CodebookDock::updateDetails() {
    const CodebookEntry* e = nullptr;
    for (const CodebookEntry& x : m_entries)
        if (x.code == m_selected)
            e = &x;
    if (!e) {
        m_details->setText(
            tr("<i>Click a code to preview it; drag it onto a token window to "
               "set that window.</i>"));
        return;
    }
    QString html = QString("<b>code %1</b>: %2<br>usage %3% encoded, %4% predicted")
                       .arg(e->code)
                       .arg(e->label.toHtmlEscaped())
                       .arg(100 * e->encodedShare, 0, 'f', 2)
                       .arg(100 * e->predictedShare, 0, 'f', 2);
    if (m_occurrences >= 0)
        html += tr("<br>%n window(s) in this clip", nullptr, m_occurrences);
    for (int i = 0; i < m_columns.size() && size_t(i) < e->values.size(); ++i)
        html += QString("%1%2 %3")
                    .arg(i % 3 == 0 ? "<br>" : " &middot; ", m_columns[i].toHtmlEscaped())
                    .arg(e->values[size_t(i)], 0, 'f', 3);
    m_details->setText(html);
}

}  // namespace ls::widgets
