#pragma once

#include <QStatusBar>

class QLabel;
class QProgressBar;
class QTimer;
class QToolButton;

namespace ls::studio {

class StudioDocument;

// The studio's status bar: the model in use, the 3D view's frame rate while playing, the
// project's save state, and the document's progress with Cancel while it works. It reports
// problems (a line here, a dialog unless quiet) and measures GUI-thread stalls for
// `listener-studio --benchmark`.
class StudioStatusBar final : public QStatusBar {
    Q_OBJECT
public:
    StudioStatusBar(StudioDocument* document, QWidget* parent);

    void setModel(const QString& path);
    // "" hides the figure (not playing).
    void setFrameRate(const QString& text);
    // Shows `message` for 10 s and, unless `quiet`, in a warning dialog titled `title`.
    void reportProblem(const QString& title, const QString& message, bool quiet = false);
    QString lastProblem() const { return m_lastProblem; }
    // The longest GUI-thread stall since the last reset, in ms. LS_PROFILE=1 also prints each
    // stall over 50 ms to stderr.
    double longestStallMs() const { return m_longestStallMs; }
    void resetStallMeter();

private:
    void updateSaveState();

    StudioDocument* m_doc;
    QProgressBar* m_progress = nullptr;
    QToolButton* m_cancel = nullptr;
    QLabel* m_model = nullptr;
    QLabel* m_fps = nullptr;
    QLabel* m_saved = nullptr;
    QTimer* m_stallTimer = nullptr;
    QString m_lastProblem;
    double m_longestStallMs = 0;
    qint64 m_lastTick = 0;
    bool m_logStalls = false;
};

}  // namespace ls::studio
