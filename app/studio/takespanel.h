#pragma once

#include <vector>

#include <QWidget>

#include "core/types/tokentrack.h"

class QLabel;
class QGridLayout;
class QPushButton;

namespace ls::studio {

// The Takes dock: N candidate tokens for one window, each a button with its code colour, id and
// probability. Hovering or focusing a take previews it on the 3D listener; clicking (or keys
// 1-9) commits it; "More" draws a fresh set. Plain data in, intents out.
class TakesPanel final : public QWidget {
    Q_OBJECT
public:
    explicit TakesPanel(QWidget* parent = nullptr);

    void setTakes(int window, const std::vector<Take>& takes);
    void clear();
    int window() const { return m_window; }
    const std::vector<Take>& takes() const { return m_takes; }
    QPushButton* takeButton(int index) const;

Q_SIGNALS:
    void previewRequested(int window, int index);  // index -1: stop previewing
    void takeChosen(int window, int index);
    void moreRequested(int window);

protected:
    bool eventFilter(QObject* watched, QEvent* event) override;
    void keyPressEvent(QKeyEvent* event) override;

private:
    QLabel* m_title = nullptr;
    QGridLayout* m_grid = nullptr;
    QPushButton* m_more = nullptr;
    std::vector<QPushButton*> m_buttons;
    std::vector<Take> m_takes;
    int m_window = -1;
};

}  // namespace ls::studio
