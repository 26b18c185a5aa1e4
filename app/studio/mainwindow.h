#pragma once

#include <QMainWindow>

class QLabel;

namespace ls::studio {

// The studio's main window. For now the shell: menus, the clip-opening path (probe + errors as
// dialogs), status bar. The panels of STUDIO.md (video, 3D listener, timeline, synchrony plots)
// arrive with the studio issue.
class MainWindow final : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);

    // Loads a speaker clip (any media file with audio). Returns false and shows a dialog naming
    // the file and the problem when it cannot be used; `quiet` suppresses the dialog (tests).
    bool openClip(const QString& path, bool quiet = false);
    QString clipDescription() const;
    QString lastError() const { return m_lastError; }

private:
    void buildMenus();
    void showKeyboardSheet();
    void showAbout();

    QLabel* m_centre = nullptr;
    QString m_clipPath;
    QString m_lastError;
};

}  // namespace ls::studio
