#pragma once

#include <QColor>
#include <QFont>
#include <QList>

#include <vector>

#include "core/types/tokentrack.h"
#include "widgets/common/timelinerow.h"
#include "widgets/timeline/tokenalternative.h"

class QMenu;

namespace ls::widgets {

// The token row, the studio's editing surface (STUDIO.md): one block per window of
// TimeAxis::windowFrames() frames, filled with codeColour(code) and labelled with the code id
// when it fits, a bar along the bottom for the chosen token's probability, a pin glyph and a
// light locked outline on pinned windows, and the accent colour on selected windows. Hovering
// shows the window's id, probability, origin and top alternatives.
//
// Selection lives in the shared TimeAxis (so the waveform and heatmap show it): a click selects
// one window, Shift+click extends from the anchor, Ctrl+click toggles one, dragging selects the
// range dragged over, a click past the last window clears. Each change emits windowsSelected.
//
// Intents (the app turns them into undoable Session edits; the widget changes no token):
//   R: resampleRequested(selection)   Ctrl+R: resampleAllRequested()
//   P: pinToggled(selection, pin) with pin = true when any selected window is unpinned
//   T: takesRequested(window) for the first selected window
//   context menu: the same, plus "Set token" with the alternatives and "Other code..."
//   double-click: seekRequested(first frame of the window)
//   dropping a code (kCodeMimeType, dragged from the Codebook dock) on a window:
//     setTokenRequested(window, code); the window under the drag is outlined meanwhile
// setHighlightedCode(c) outlines every window whose token is c (the dock's selected code).
// The app normally binds these keys to window-wide QActions; the slots below do the same work.
// A frame range the performance is changed over (steering, intensity, smoothing), drawn as a
// band along the top of the token row in `colour` (stacked when ranges of different colours
// overlap); `label` joins the hover text of its windows.
struct AdjustedRange {
    int begin = 0, end = 0;  // frames [begin, end)
    QString label;
    QColor colour = QColor(0xc0, 0x84, 0xfc);
};

class TokenTimeline final : public TimelineRow {
    Q_OBJECT
public:
    explicit TokenTimeline(TimeAxis* axis, QWidget* parent = nullptr);

    // The performance, one entry per window (window k covers frames [k w, (k + 1) w)).
    void setTokens(std::vector<TokenEntry> tokens);
    // Updates one window (a live edit); repaints only that block. Out of range: ignored.
    void setToken(int window, const TokenEntry& entry);
    const std::vector<TokenEntry>& tokens() const { return m_tokens; }
    // Per-window top alternatives, most probable first; may be shorter than the token list.
    void setAlternatives(WindowAlternatives alternatives);
    void setWindowAlternatives(int window, std::vector<TokenAlternative> alternatives);
    const WindowAlternatives& alternatives() const { return m_alternatives; }
    // The codebook size K, the range of "Other code..." (0..K-1); default 200.
    void setCodebookSize(int size);
    int codebookSize() const { return m_codebookSize; }
    // Outlines the windows using `code` (-1: none).
    void setHighlightedCode(int code);
    int highlightedCode() const { return m_highlightCode; }

    void setAdjustedRanges(std::vector<AdjustedRange> ranges);
    const std::vector<AdjustedRange>& adjustedRanges() const { return m_adjusted; }

    // The window under pixel x, or -1 past the tokens.
    int windowAtX(double x) const;
    // The block of window k in widget pixels (may lie outside the visible area).
    QRectF windowRect(int window) const;
    // The hover text of window k (rich text), empty when out of range.
    QString toolTipText(int window) const;
    // The context menu for the current selection (window = the one right-clicked); the caller
    // owns it. Exposed so tests can trigger its actions.
    QMenu* createContextMenu(int window);

    QSize sizeHint() const override { return {640, 46}; }
    QSize minimumSizeHint() const override { return {120, 28}; }

public Q_SLOTS:
    void resampleSelection();
    void togglePinSelection();
    void openTakesForSelection();

Q_SIGNALS:
    void windowsSelected(const QList<int>& windows);
    void resampleRequested(const QList<int>& windows);
    void resampleAllRequested();
    void pinToggled(const QList<int>& windows, bool pin);
    void takesRequested(int window);
    void setTokenRequested(int window, int code);
    void seekRequested(int frame);

protected:
    void paintEvent(QPaintEvent* event) override;
    bool event(QEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void mouseDoubleClickEvent(QMouseEvent* event) override;
    void keyPressEvent(QKeyEvent* event) override;
    void contextMenuEvent(QContextMenuEvent* event) override;
    void dragEnterEvent(QDragEnterEvent* event) override;
    void dragMoveEvent(QDragMoveEvent* event) override;
    void dragLeaveEvent(QDragLeaveEvent* event) override;
    void dropEvent(QDropEvent* event) override;

private:
    void select(QList<int> windows);
    void paintBlock(QPainter& p, int window) const;

    std::vector<TokenEntry> m_tokens;
    WindowAlternatives m_alternatives;
    std::vector<AdjustedRange> m_adjusted;
    int m_codebookSize = 200;
    int m_highlightCode = -1;
    int m_dropWindow = -1;
    int m_dragOrigin = -1;
    QFont m_smallFont;  // for labels that do not fit the row font (set in paintEvent)
};

}  // namespace ls::widgets
