#pragma once

#include <QWidget>

#include <vector>

#include "widgets/codebook/codebookentry.h"

namespace ls::widgets {

// The 2D map of the code vectors: one dot per code at its mapPosition (fitted to the widget,
// aspect kept), coloured with codeColour, area by usage, dead codes as hollow rings; the
// selected code and its neighbours-to-be-shown are ringed with the accent. Hover shows the
// code's id and label; a click emits codeClicked.
class CodeMapView final : public QWidget {
    Q_OBJECT
public:
    explicit CodeMapView(QWidget* parent = nullptr);
    void setEntries(const std::vector<CodebookEntry>* entries);
    void setSelectedCode(int code);
    // The widget position of a code's dot, and the code nearest a position within 8 px (-1).
    QPointF dotPosition(int code) const;
    int codeAt(QPointF pos) const;

    QSize sizeHint() const override { return {280, 280}; }
    QSize minimumSizeHint() const override { return {120, 120}; }

Q_SIGNALS:
    void codeClicked(int code);

protected:
    void paintEvent(QPaintEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    bool event(QEvent* event) override;

private:
    const std::vector<CodebookEntry>* m_entries = nullptr;
    int m_selected = -1;
};

}  // namespace ls::widgets
