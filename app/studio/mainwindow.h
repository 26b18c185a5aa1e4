#pragma once

#include <QElapsedTimer>
#include <QList>
#include <QMainWindow>
#include <QPixmap>

#include "core/session/clip.h"

class QAction;

namespace ls::widgets {
class CodebookDock;
class MeshView;
class SynchronyPlots;
class TimeAxis;
class TimelinePanel;
class TransportBar;
}  // namespace ls::widgets

namespace ls::studio {

class ClipOpener;
class CodebookAtlasBuilder;
class CodebookPanel;
class ListenerView;
class Playback;
class ProjectFiles;
class Recovery;
class SpeakerVideo;
class StudioDocument;
class StudioStatusBar;
class SynchronyView;
class TakesPanel;
class WindowEditor;

// The studio window (STUDIO.md): speaker video, the 3D listener, the transport, the shared
// timeline (waveform, token row, probability heatmap), the synchrony plots and the Takes and
// Codebook docks around one StudioDocument. It holds the layout, the actions and the wiring;
// each concern is its own class that listens to the document: ListenerView, SpeakerVideo,
// SynchronyView, CodebookPanel, WindowEditor (editing), ClipOpener (opening, models),
// ProjectFiles (saving, exports), Recovery (autosave) and StudioStatusBar.
class MainWindow final : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    // Opens a media file (sibling motion files are picked up, see siblingSources) or a project
    // (.lsproj). False at once, with a dialog unless `quiet`, when the file cannot be used;
    // otherwise loading continues on a worker thread.
    bool openClip(const QString& path, bool quiet = false);
    // A video without a speaker motion track is tracked first (cached, see trackCachePath) and
    // opened with the audio+motion model; if no face is found, with the audio-only model.
    bool openSources(const ClipSources& sources, bool quiet = false);
    // What File > Choose Model does once a file is chosen (ClipOpener::useModel).
    bool useModel(const QString& path, bool quiet = false);
    void setModelPath(const QString& path);
    QString modelPath() const;
    // Shows the performance on a FLAME face (.npz) or "proxy" and records it in the document
    // (ListenerView::useFace).
    bool useFace(const QString& path, bool quiet = false);
    QString faceName() const;
    // Opens an autosave left by a studio that did not close cleanly (what "Recover" does).
    void recoverUnsavedWork(const QString& autosavePath, bool quiet = false);
    // Renders the performance to an MP4 on the worker (ProjectFiles::exportVideoTo).
    bool exportVideoTo(const QString& path, bool quiet = false);
    // Selects a code in the Codebook dock: highlights its windows and plays its snippet.
    void previewCode(int code);
    bool isPreviewingCode() const;
    void selectWindows(const QList<int>& windows);
    void openTakes(int window);

    StudioDocument* document() const { return m_doc; }
    Playback* playback() const { return m_playback; }
    widgets::TimeAxis* timeAxis() const { return m_axis; }
    widgets::TimelinePanel* timeline() const { return m_timeline; }
    widgets::MeshView* meshView() const;
    widgets::SynchronyPlots* synchronyPlots() const;
    TakesPanel* takesPanel() const;
    widgets::CodebookDock* codebookDock() const;
    CodebookAtlasBuilder* atlasBuilder() const;
    // The last problem reported (status bar line or dialog).
    QString lastError() const;
    QString clipDescription() const;
    // Blocks until background work finished (tests).
    void waitUntilIdle();
    // The window as on screen. QWidget::grab leaves out the 3D view (a native child window):
    // this paints its pixels in.
    QPixmap screenshot();
    // The longest GUI-thread stall since the last reset, in ms (the studio's --benchmark).
    double longestStallMs() const;
    void resetStallMeter();

protected:
    void closeEvent(QCloseEvent* event) override;
    void dragEnterEvent(QDragEnterEvent* event) override;
    void dropEvent(QDropEvent* event) override;

private:
    void buildWidgets();
    void buildActions();
    void buildMenus();
    void connectWidgets();
    void onSessionReplaced();
    void onFrame(int frame);
    void updateTitle();
    void updateActions();

    StudioDocument* m_doc = nullptr;
    Playback* m_playback = nullptr;
    StudioStatusBar* m_status = nullptr;
    widgets::TimeAxis* m_axis = nullptr;
    widgets::TransportBar* m_transport = nullptr;
    widgets::TimelinePanel* m_timeline = nullptr;
    ListenerView* m_listener = nullptr;
    SpeakerVideo* m_video = nullptr;
    SynchronyView* m_synchrony = nullptr;
    CodebookPanel* m_codebook = nullptr;
    WindowEditor* m_editor = nullptr;
    ProjectFiles* m_files = nullptr;
    ClipOpener* m_opener = nullptr;
    Recovery* m_recovery = nullptr;

    QAction* m_generateRestAction = nullptr;
    QList<QAction*> m_sessionActions;  // enabled with a session, while not busy
    QElapsedTimer m_playheadClock;     // the timeline's playhead moves at most kPlayheadHz
};

}  // namespace ls::studio
