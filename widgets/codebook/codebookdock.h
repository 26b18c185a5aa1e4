#pragma once

#include <QStringList>
#include <QWidget>

#include <vector>

#include "widgets/codebook/codebookentry.h"

class QComboBox;
class QLabel;
class QSplitter;
class QToolButton;

namespace ls::widgets {

class CodebookGrid;
class CodeMapView;

// The Codebook dock's content (STUDIO.md, docs/inspector.md): a "Sort by" row, the atlas grid
// of code thumbnails (CodebookGrid) and beside it the 2D map (CodeMapView) with the selected
// code's details under it. Plain data in (setEntries), intents out; it changes no token.
//
// Sorting: by code id, encoded usage, predicted usage, label, or any summary column
// (setSummaryColumns names them; entry.values holds them in that order), ascending or
// descending.
//
// Intents: clicking a code in the grid or on the map selects it and emits
// codePreviewRequested(code) (the app previews the snippet on the 3D listener and highlights
// the code's windows in the clip); dragging a thumbnail starts a drag of kCodeMimeType.
class CodebookDock final : public QWidget {
    Q_OBJECT
public:
    // The fixed sort keys before the summary columns.
    enum SortKey { ByCode = 0, ByEncodedUsage, ByPredictedUsage, ByLabel, FirstSummaryColumn };

    explicit CodebookDock(QWidget* parent = nullptr);
    ~CodebookDock() override;

    void setSummaryColumns(const QStringList& names);
    QStringList summaryColumns() const { return m_columns; }
    void setEntries(std::vector<CodebookEntry> entries);
    const std::vector<CodebookEntry>& entries() const { return m_entries; }
    // Header text over the grid (e.g. the model id and the usage data).
    void setCaption(const QString& caption);

    // key: a SortKey or FirstSummaryColumn + column index.
    void sortBy(int key, Qt::SortOrder order);
    int sortKey() const { return m_sortKey; }
    Qt::SortOrder sortOrder() const { return m_sortOrder; }
    // Codes in the grid's order (top left first).
    std::vector<int> displayOrder() const { return m_order; }

    void setSelectedCode(int code);
    int selectedCode() const { return m_selected; }
    // How many windows of the current clip use the selected code (shown in the details).
    void setOccurrences(int windows);

    CodebookGrid* grid() const { return m_grid; }
    CodeMapView* map() const { return m_map; }
    QComboBox* sortBox() const { return m_sortBox; }

Q_SIGNALS:
    void codePreviewRequested(int code);

protected:
    // Narrow (a side dock): the map and details go under the grid instead of beside it.
    void resizeEvent(QResizeEvent* event) override;

private:
    void rebuildSortBox();
    void resort();
    void updateDetails();
    void select(int code);

    std::vector<CodebookEntry> m_entries;
    QStringList m_columns;
    std::vector<int> m_order;
    int m_sortKey = ByCode;
    Qt::SortOrder m_sortOrder = Qt::AscendingOrder;
    int m_selected = -1, m_occurrences = -1;
    QSplitter* m_splitter = nullptr;
    bool m_userSplit = false;  // the user moved the splitter: keep their sizes
    QComboBox* m_sortBox = nullptr;
    QToolButton* m_orderButton = nullptr;
    QLabel* m_caption = nullptr;
    QLabel* m_details = nullptr;
    CodebookGrid* m_grid = nullptr;
    CodeMapView* m_map = nullptr;
};

}  // namespace ls::widgets
