#pragma once

#include <QMimeData>
#include <QTimer>
#include <QWidget>

#include <vector>

#include "widgets/codebook/codebookentry.h"

namespace ls::widgets {

// The atlas: code thumbnails in a grid, in the order given (the dock sorts). Each cell shows
// the thumbnail's first frame, a codeColour strip with the code id and label, and a usage bar;
// hovering a cell plays its frames (about 8 per second). The selected code has the accent
// outline, dead codes (no usage) are dimmed.
//
// Intents: a click emits codeClicked(code); dragging a cell starts a QDrag carrying
// kCodeMimeType with the code id (the token timeline accepts drops to set that window's token).
class CodebookGrid final : public QWidget {
    Q_OBJECT
public:
    explicit CodebookGrid(QWidget* parent = nullptr);

    // `entries` must outlive the grid's use of them (the dock owns them); `order` lists indices
    // into `entries`, top left first.
    void setEntries(const std::vector<CodebookEntry>* entries, std::vector<int> order);
    void setSelectedCode(int code);
    int selectedCode() const { return m_selected; }
    // The code under a widget position (-1: none), and a code's cell.
    int codeAt(QPoint pos) const;
    QRect cellRect(int code) const;
    // The thumbnail frame shown for `code` (advances while hovered).
    int shownFrame(int code) const;
    int hoveredCode() const { return m_hovered; }
    void setCellSize(QSize size);
    // The payload of a dragged code: kCodeMimeType with the decimal id, and the id as text.
    // The caller owns it.
    static QMimeData* mimeDataForCode(int code);

    QSize sizeHint() const override;
    bool hasHeightForWidth() const override { return true; }
    int heightForWidth(int width) const override;

Q_SIGNALS:
    void codeClicked(int code);

protected:
    void paintEvent(QPaintEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void leaveEvent(QEvent* event) override;
    void resizeEvent(QResizeEvent* event) override;

private:
    int columns() const;
    const CodebookEntry* entryFor(int code) const;
    void setHovered(int code);

    const std::vector<CodebookEntry>* m_entries = nullptr;
    std::vector<int> m_order;
    QSize m_cell{88, 108};
    int m_selected = -1, m_hovered = -1, m_frame = 0, m_pressedCode = -1;
    QPoint m_pressPos;
    QTimer m_animation;
};

}  // namespace ls::widgets
