#pragma once

#include <memory>
#include <optional>
#include <vector>

#include <QElapsedTimer>
#include <QMainWindow>
#include <QPixmap>
#include <QStringList>

#include "core/eval/cuemarks.h"
#include "core/face/facemodel.h"
#include "core/media/videoreader.h"
#include "core/session/clip.h"
#include "widgets/timeline/tokenalternative.h"

class QAction;
class QComboBox;
class QLabel;
class QMenu;
class QProgressBar;
class QToolButton;
class QTimer;

namespace ls::widgets {
class CodebookDock;
class MeshView;
class SynchronyPlots;
class TimeAxis;
class TimelinePanel;
class TransportBar;
class VideoView;
}  // namespace ls::widgets

namespace ls::studio {

class CodebookAtlasBuilder;
struct CodebookAtlasData;
class Playback;
class StudioDocument;
class TakesPanel;

// The studio window (STUDIO.md): speaker video, the 3D listener, the transport, the shared
// timeline (waveform, token row, probability heatmap), the synchrony plots and the Takes dock
// around one StudioDocument. Widget intents become undoable document edits here.
class MainWindow final : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    // Opens a clip. `path` may be a media file (sibling motion files are picked up, see
    // siblingSources) or a project (.lsproj). Returns false at once, with a dialog unless
    // `quiet`, when the file cannot be used; otherwise loading continues on a worker thread.
    bool openClip(const QString& path, bool quiet = false);
    // A video without a speaker motion track is tracked first (core/track, on the worker, with
    // progress and Cancel; the track is cached, see trackCachePath) and then opened with the
    // audio+motion model; if no face is found it opens with the audio-only model and says so.
    bool openSources(const ClipSources& sources, bool quiet = false);
    // Where the tracked speaker motion of `video` is kept: the app's data folder, keyed by the
    // file's path, size and modification time (LS_TRACK_CACHE_DIR overrides the folder).
    static QString trackCachePath(const QString& video);
    // The speaker motion / ground-truth files found next to a media file: <stem>.speaker.json,
    // <stem>_speaker.json, speaker.json or speaker_motion.npy; <stem>.listener.json, ...,
    // listener.json or listener_motion.npy.
    static ClipSources siblingSources(const QString& mediaPath);

    StudioDocument* document() const { return m_doc; }
    Playback* playback() const { return m_playback; }
    widgets::TimeAxis* timeAxis() const { return m_axis; }
    widgets::TimelinePanel* timeline() const { return m_timeline; }
    widgets::MeshView* meshView() const { return m_mesh; }
    widgets::SynchronyPlots* synchronyPlots() const { return m_plots; }
    TakesPanel* takesPanel() const { return m_takes; }
    widgets::CodebookDock* codebookDock() const { return m_codebook; }
    CodebookAtlasBuilder* atlasBuilder() const { return m_atlasBuilder; }
    // Selects a code in the Codebook dock: highlights its windows in the token row and plays its
    // snippet on the 3D listener (until playback or a seek).
    void previewCode(int code);
    bool isPreviewingCode() const { return m_codePreviewCode >= 0; }
    QString lastError() const { return m_lastError; }
    QString clipDescription() const;
    QString modelPath() const { return m_modelPath; }
    // Shows the performance on a FLAME face (.npz) or "proxy", and records it in the document
    // (an undoable edit with a session open; saved with the project). False, with a dialog
    // unless `quiet`, when the file cannot be loaded: the face shown stays.
    bool useFace(const QString& path, bool quiet = false);
    // The face shown: "proxy" or the FLAME file's path.
    QString faceName() const { return m_faceName; }
    void setModelPath(const QString& path);
    // What File > Choose Model does once a file is chosen: generates the open clip again with
    // this model (after asking to discard unsaved edits, unless `quiet`) and opens later clips
    // with it. False, with a dialog unless `quiet`, when the bundle does not load or the open
    // clip has no speaker motion and the model needs it; the session stays as it was.
    bool useModel(const QString& path, bool quiet = false);
    // Opens an autosave left by a studio that did not close cleanly (what "Recover" does): the
    // performance comes back marked unsaved, and the autosave is removed once it opened.
    void recoverUnsavedWork(const QString& autosavePath, bool quiet = false);
    // Blocks until background work finished (tests).
    void waitUntilIdle();
    // The window as on screen. QWidget::grab leaves out the 3D view (a native child window):
    // this paints its pixels in.
    QPixmap screenshot();
    // Renders the current performance to an MP4 (speaker video beside the listener when the
    // clip has one, with the clip's audio) on the worker thread; false when it cannot start.
    bool exportVideoTo(const QString& path, bool quiet = false);
    // Selection helpers (the token row drives them; tests call them directly).
    void selectWindows(const QList<int>& windows);
    void openTakes(int window);
    // The longest GUI-thread stall seen since the last reset, in ms (the studio's --benchmark).
    double longestStallMs() const { return m_longestStallMs; }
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
    void showError(const QString& title, const QString& message, bool quiet = false);
    bool openWithModel(const ClipSources& sources, bool quiet, const QString& note = {});
    void trackThenOpen(const ClipSources& sources, bool quiet);
    void onSessionReplaced();
    void onTokensChanged(const std::vector<int>& windows);
    void onFrame(int frame);
    void refreshTokenRow(const std::vector<int>& windows, bool all);
    void refreshMotion();
    // Poses the 3D listener at a (fractional) frame: linear between the two motion frames, so
    // playback draws at the display rate, not only at the motion's 30 fps.
    void updateMeshAt(double frame);
    void updateTitle();
    void updateActions();
    void stepFrames(int delta);
    void stepWindows(int delta);
    QList<int> selection() const;
    // Loops the selected windows (or stops looping) in playback and on the time axis.
    void setLooping(bool on);
    void resampleSelection();
    void togglePinSelection();
    void previewTake(int window, int index);
    void chooseTake(int window, int index);
    void setTokenByHand();
    bool saveProject(bool saveAs);
    bool confirmDiscard();
    void exportFlame();
    void exportNpy();
    void exportVideo();
    void showOpenDialog();
    void openProjectDialog();
    void chooseModel();
    void chooseFace();
    // Makes `face` the one shown (no-op when it is); on a load failure shows the proxy head and
    // keeps the problem in m_faceProblem for reportFaceProblem.
    void showFace(const QString& face);
    void installFace(std::shared_ptr<FaceModel> face, const QString& name);
    void onFaceChanged(const QString& face);
    // Re-measures what depends on the face (lip curves, the codebook atlas) and redraws.
    void refreshForFace();
    void rebuildAtlas();
    // After a project opened: says (dialog unless quiet) when its face could not be loaded.
    void reportFaceProblem(bool quiet);
    void addRecent(const QString& path);
    void rebuildRecentMenu();
    void autosave();
    void checkRecovery();
    void showKeyboardSheet();
    void onAtlasReady(std::shared_ptr<const CodebookAtlasData> atlas);
    void updateCodebookUsage();
    void stopCodePreview();
    void showAbout();

    StudioDocument* m_doc = nullptr;
    Playback* m_playback = nullptr;
    widgets::TimeAxis* m_axis = nullptr;
    widgets::VideoView* m_video = nullptr;
    widgets::MeshView* m_mesh = nullptr;
    widgets::TransportBar* m_transport = nullptr;
    widgets::TimelinePanel* m_timeline = nullptr;
    widgets::SynchronyPlots* m_plots = nullptr;
    TakesPanel* m_takes = nullptr;
    widgets::CodebookDock* m_codebook = nullptr;
    CodebookAtlasBuilder* m_atlasBuilder = nullptr;
    std::shared_ptr<const CodebookAtlasData> m_atlas;
    QString m_atlasModel;  // the model path the atlas was (or is being) built for
    QTimer* m_usageTimer = nullptr;
    QTimer* m_codePreviewTimer = nullptr;
    int m_codePreviewCode = -1, m_codePreviewFrame = 0;
    QProgressBar* m_progressBar = nullptr;
    QToolButton* m_cancel = nullptr;
    QLabel* m_statusModel = nullptr;
    QLabel* m_statusSaved = nullptr;
    QLabel* m_statusFps = nullptr;
    QMenu* m_recentMenu = nullptr;
    QTimer* m_autosaveTimer = nullptr;
    QTimer* m_stallTimer = nullptr;

    QAction* m_resampleAction = nullptr;
    QAction* m_resampleAllAction = nullptr;
    QAction* m_pinAction = nullptr;
    QAction* m_takesAction = nullptr;
    QAction* m_setTokenAction = nullptr;
    QAction* m_saveAction = nullptr;
    QAction* m_saveAsAction = nullptr;
    QAction* m_generateRestAction = nullptr;
    QList<QAction*> m_sessionActions;

    std::shared_ptr<FaceModel> m_face;  // shared with worker jobs (video export)
    QString m_faceName = QStringLiteral("proxy");
    QString m_faceProblem;
    QString m_modelPath;
    QString m_audioModelPath;
    std::optional<VideoReader> m_videoReader;
    Vertices m_posed;
    Eigen::Matrix<float, 1, kMotionDims> m_poseRow;  // an interpolated frame
    // Synchrony caches: per-frame series of the speaker (fixed per clip) and the listener
    // (re-posed only where the motion changed).
    std::vector<double> m_speakerLip, m_speakerNod, m_listenerLip, m_truthLip, m_truthNod;
    std::vector<SpeechCue> m_cues;  // the clip's speech cues (markers, per-cue answers)
    MotionMatrix m_lastMotion;
    widgets::WindowAlternatives m_alternatives;
    int m_previewWindow = -1;
    QString m_lastError;
    QString m_openNote;  // said in the status bar once the clip being opened is ready
    QString m_autosavePath;
    QElapsedTimer m_playheadClock;
    double m_longestStallMs = 0;
    bool m_logStalls = false;
    bool m_atlasDeferred = false;  // until a long clip's rest is generated
    qint64 m_lastTick = 0;
};

}  // namespace ls::studio
