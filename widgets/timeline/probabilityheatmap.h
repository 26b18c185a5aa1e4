#pragma once

#include <QList>

#include <vector>

#include "widgets/common/timelinerow.h"
#include "widgets/timeline/tokenalternative.h"

namespace ls::widgets {

// The optional row under the token row: windows x top codes. Each row is one code (the codes
// with the highest summed probability over the clip, most prominent on top, at most
// maxRows(), default 8); a cell is p(code | window) through heatColour (viridis, absolute
// probability; codes outside a window's given alternatives count 0). The chosen code of each window
// carries a white mark; each row starts with a codeColour swatch and the code id at the left edge.
// Shares the time axis with the other rows (zoom, scroll, playhead, selection).
//
// Intents: click selects the window (windowsSelected, like the token row); double-click on a
// cell asks to set that window to that code (setTokenRequested).
class ProbabilityHeatmap final : public TimelineRow {
    Q_OBJECT
public:
    explicit ProbabilityHeatmap(TimeAxis* axis, QWidget* parent = nullptr);

    // Per-window alternatives (most probable first) and each window's chosen code (-1: none).
    void setData(WindowAlternatives alternatives, std::vector<int> chosenCodes);
    void setMaxRows(int rows);
    int maxRows() const { return m_maxRows; }
    // The codes shown, top row first.
    const std::vector<int>& rowCodes() const { return m_rowCodes; }
    // p(code | window) as drawn (0 when not among the window's alternatives).
    float probability(int window, int code) const;
    // The cell under a widget position: (window, code), or (-1, -1).
    std::pair<int, int> cellAt(QPointF pos) const;

    QSize sizeHint() const override { return {640, 84}; }
    QSize minimumSizeHint() const override { return {120, 30}; }

Q_SIGNALS:
    void windowsSelected(const QList<int>& windows);
    void setTokenRequested(int window, int code);

protected:
    void paintEvent(QPaintEvent* event) override;
    bool event(QEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseDoubleClickEvent(QMouseEvent* event) override;

private:
    void rebuildRows();
    double rowHeight() const;

    WindowAlternatives m_alternatives;
    std::vector<int> m_chosen;
    std::vector<int> m_rowCodes;
    int m_maxRows = 8;
};

}  // namespace ls::widgets
