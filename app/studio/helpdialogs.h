#pragma once

class QWidget;

namespace ls::studio {

// Help > Keyboard Shortcuts: every key of the studio (STUDIO.md) in one table.
void showKeyboardShortcuts(QWidget* parent);
// Help > About.
void showAboutStudio(QWidget* parent);

}  // namespace ls::studio
