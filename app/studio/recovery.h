#pragma once

#include <QObject>
#include <QString>

class QTimer;
class QWidget;

namespace ls::studio {

class StudioDocument;
class StudioStatusBar;

// Crash recovery: every 30 s (LS_AUTOSAVE_MS overrides) unsaved edits are written to one
// autosave per running studio in recoveryDirectory(); a clean exit removes it. At start-up an
// autosave left by a studio that did not close cleanly is offered back (Recover / Discard /
// Ignore; LS_NO_RECOVERY_PROMPT skips the prompt).
class Recovery final : public QObject {
    Q_OBJECT
public:
    Recovery(StudioDocument* document, StudioStatusBar* status, QWidget* window);

    QString autosavePath() const { return m_autosavePath; }
    // Asks about each autosave of another studio (call once the window shows).
    void offerLeftovers();
    // Opens an autosave (what "Recover" does): the performance comes back marked unsaved, and
    // the autosave is removed once it opened; emits recovered.
    void recover(const QString& autosavePath, bool quiet = false);
    // A clean exit: this studio's autosave goes.
    void removeOwnAutosave();

Q_SIGNALS:
    void recovered(bool quiet);

private:
    void autosave();

    StudioDocument* m_doc;
    StudioStatusBar* m_status;
    QWidget* m_window;
    QString m_autosavePath;
    QTimer* m_timer = nullptr;
};

}  // namespace ls::studio
