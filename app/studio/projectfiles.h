#pragma once

#include <functional>

#include <QObject>
#include <QString>

#include "core/base/result.h"

class QMenu;
class QWidget;

namespace ls::studio {

class ListenerView;
class SpeakerVideo;
class StudioDocument;
class StudioStatusBar;

// What the studio writes: the project (Save, Save As, the question before unsaved edits are
// discarded), the recent-files list, and the exports (FLAME JSON, L2L .npy, MP4 video on the
// worker). A new file export is one method here over exportFile and one menu entry.
class ProjectFiles final : public QObject {
    Q_OBJECT
public:
    ProjectFiles(StudioDocument* document, ListenerView* listener, SpeakerVideo* video,
                 StudioStatusBar* status, QWidget* window);

    // Saves the project (asking for a path when it has none, or `saveAs`); false when the user
    // cancelled or it could not be written (said in a dialog).
    bool save(bool saveAs);
    // Before unsaved edits would be lost: Save / Discard / Cancel. True when it may go on.
    bool confirmDiscard();
    // File > Open Recent (up to 8 files, kept in QSettings); choosing one emits openRequested.
    QMenu* recentMenu() const { return m_recentMenu; }
    void addRecent(const QString& path);

    void exportFlame();
    void exportNpy();
    void exportGltf();
    void exportLiveLinkCsv();
    void exportVideo();
    // Renders the current performance to an MP4 (speaker video beside the listener when the
    // clip has one, with the clip's audio) on the worker thread; false when it cannot start.
    bool exportVideoTo(const QString& path, bool quiet = false);

Q_SIGNALS:
    void openRequested(const QString& path);
    // The project was written to `path` (its name may have changed).
    void saved(const QString& path);

private:
    void rebuildRecentMenu();
    // Asks for a path (suggested: the clip's name + `suffix`), writes it with `write`, and says
    // where it went or what went wrong.
    void exportFile(const QString& title, const QString& suffix, const QString& filter,
                    const std::function<Status(const QString&)>& write);
    QString suggestedName(const QString& suffix) const;

    StudioDocument* m_doc;
    ListenerView* m_listener;
    SpeakerVideo* m_video;
    StudioStatusBar* m_status;
    QWidget* m_window;
    QMenu* m_recentMenu = nullptr;
};

}  // namespace ls::studio
