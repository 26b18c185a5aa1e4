#include "app/studio/takespanel.h"

#include <QEvent>
#include <QGridLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QPushButton>
#include <QVBoxLayout>

#include "widgets/common/codepalette.h"

namespace ls::studio {

TakesPanel::TakesPanel(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    m_title = new QLabel(this);
    m_title->setWordWrap(true);
    layout->addWidget(m_title);
    m_grid = new QGridLayout;
    layout->addLayout(m_grid);
    m_more = new QPushButton(tr("More takes"), this);
    m_more->setToolTip(tr("Draw a fresh set of candidates for this window"));
    connect(m_more, &QPushButton::clicked, this, [this]() {
        if (m_window >= 0)
            Q_EMIT moreRequested(m_window);
    });
    layout->addWidget(m_more);
    layout->addStretch(1);
    setFocusPolicy(Qt::StrongFocus);
    clear();
}

void TakesPanel::clear() {
    setTakes(-1, {});
}

QPushButton* TakesPanel::takeButton(int index) const {
    return index >= 0 && index < int(m_buttons.size()) ? m_buttons[size_t(index)] : nullptr;
}

void TakesPanel::setTakes(int window, const std::vector<Take>& takes) {
    for (QPushButton* b : m_buttons)
        b->deleteLater();
    m_buttons.clear();
    m_window = window;
    m_takes = takes;
    m_more->setEnabled(window >= 0);
    if (window < 0) {
        m_title->setText(
            tr("<b>Takes</b><br><span style='color:#999'>Select a window in the "
               "token row and press T to see candidate tokens for it.</span>"));
        return;
    }
    m_title->setText(tr("<b>Window %1</b>: %2 takes. Hover to preview, click or press 1-%2 to "
                        "choose.")
                         .arg(window)
                         .arg(takes.size()));
    for (size_t i = 0; i < takes.size(); ++i) {
        const Take& t = takes[i];
        auto* b = new QPushButton(this);
        b->setText(tr("%1  code %2\np = %3").arg(i + 1).arg(t.code).arg(t.probability, 0, 'f', 3));
        const QColor c = widgets::codeColour(t.code);
        b->setStyleSheet(QStringLiteral("QPushButton { border-left: 8px solid %1; padding: 6px; "
                                        "text-align: left; }")
                             .arg(c.name()));
        b->setMinimumHeight(44);
        b->installEventFilter(this);
        connect(b, &QPushButton::clicked, this,
                [this, i]() { Q_EMIT takeChosen(m_window, int(i)); });
        m_grid->addWidget(b, int(i / 2), int(i % 2));
        m_buttons.push_back(b);
    }
}

bool TakesPanel::eventFilter(QObject* watched, QEvent* event) {
    for (size_t i = 0; i < m_buttons.size(); ++i) {
        if (watched != m_buttons[i])
            continue;
        if (event->type() == QEvent::Enter || event->type() == QEvent::FocusIn)
            Q_EMIT previewRequested(m_window, int(i));
        else if (event->type() == QEvent::Leave)
            Q_EMIT previewRequested(m_window, -1);
    }
    return QWidget::eventFilter(watched, event);
}

void TakesPanel::keyPressEvent(QKeyEvent* event) {
    const int digit = event->key() - Qt::Key_1;
    if (m_window >= 0 && digit >= 0 && digit < int(m_takes.size()) && digit < 9) {
        Q_EMIT takeChosen(m_window, digit);
        return;
    }
    QWidget::keyPressEvent(event);
}

}  // namespace ls::studio
