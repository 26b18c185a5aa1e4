#pragma once

#include <QObject>
#include <QString>

#include "core/session/clip.h"

class QWidget;

namespace ls::studio {

class ListenerView;
class ProjectFiles;
class StudioDocument;
class StudioStatusBar;

// How a clip becomes a session: a media file with the motion files beside it, a project, or
// the sources of the Open Clip dialog; a video without speaker motion is tracked first (on the
// worker, cached, see trackCachePath); the model follows chooseModelForClip (the audio-only
// model for a clip without speaker motion). Also the model choice and New Seed, which open the
// clip again. Problems go to the status bar (and a dialog unless quiet).
class ClipOpener final : public QObject {
    Q_OBJECT
public:
    ClipOpener(StudioDocument* document, ProjectFiles* files, ListenerView* listener,
               StudioStatusBar* status, QWidget* window);

    // A media file (sibling motion files are picked up) or a project (.lsproj). False at once
    // when the file cannot be used; otherwise loading continues on the worker.
    bool openClip(const QString& path, bool quiet = false);
    bool openSources(const ClipSources& sources, bool quiet = false);
    QString modelPath() const { return m_modelPath; }
    // The model later clips open with.
    void setModelPath(const QString& path);
    // Generates the open clip again with this model (after asking to discard unsaved edits,
    // unless `quiet`) and opens later clips with it. False when the bundle does not load or
    // the open clip has no speaker motion and the model needs it; the session stays.
    bool useModel(const QString& path, bool quiet = false);

    // The menu entries: File > Open Clip, Open Project, Choose Model; Generate > New Seed.
    void showOpenDialog();
    void showOpenProjectDialog();
    void showChooseModelDialog();
    void askNewSeed();

private:
    void trackThenOpen(const ClipSources& sources, bool quiet);
    bool openWithModel(const ClipSources& sources, bool quiet, const QString& note = {});

    StudioDocument* m_doc;
    ProjectFiles* m_files;
    ListenerView* m_listener;
    StudioStatusBar* m_status;
    QWidget* m_window;
    QString m_modelPath;
    QString m_audioModelPath;
    QString m_openNote;  // said in the status bar once the clip being opened is ready
};

}  // namespace ls::studio
