#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <QObject>
#include <QString>
#include <QUndoStack>

#include "app/studio/sessionviews.h"
#include "core/base/result.h"
#include "core/session/project.h"
#include "core/session/session.h"

class QThread;

namespace ls {
class CallbackProgress;
}

namespace ls::studio {

// An edit of the session: returns the windows whose token changed.
using EditOperation = std::function<std::vector<int>(Session&)>;

// "nod +2.0, calm +1.0" (empty when all strengths are 0).
QString steeringText(const std::array<double, kIntents>& strengths);

// One frame of listener motion (a row of a MotionMatrix).
using MotionFrame = Eigen::Matrix<float, 1, kMotionDims>;

// Gives the calling (worker) thread a lower CPU priority than the GUI thread.
void lowerCurrentThreadPriority();

// The open performance: a core Session, its undo stack and the project file it belongs to.
// Widgets never see it; MainWindow turns their intents into calls here. Every edit is a
// QUndoCommand over a pure Session edit; long work (loading, generating) runs on a worker
// thread with progress and cancel, and the document refuses edits while it runs.
class StudioDocument final : public QObject {
    Q_OBJECT
public:
    explicit StudioDocument(QObject* parent = nullptr);
    ~StudioDocument() override;

    bool hasSession() const { return m_session != nullptr; }
    Session* session() { return m_session.get(); }
    const Session* session() const { return m_session.get(); }
    QUndoStack* undoStack() { return &m_undo; }
    bool isBusy() const { return m_worker != nullptr; }
    QString projectPath() const { return m_projectPath; }
    // The face the performance is shown and exported on: "proxy" or a FLAME .npz path. It is
    // saved in the project (relative to it when possible) and restored by openProject.
    QString face() const { return m_face; }
    // Chooses the face: with a session an undoable edit (the project is then modified), without
    // one it is kept for the next clip. Emits faceChanged.
    void setFace(const QString& face);
    bool isModified() const { return hasSession() && !m_undo.isClean(); }
    // "name: 12.40 s, 13 windows, speaker motion, ground truth"; empty without a session.
    QString clipDescription() const;
    // The face the worker measures lip curvature with when it opens a session (views()).
    void setViewFace(std::shared_ptr<const FaceModel> face) { m_viewFace = std::move(face); }
    // What the worker derived from the current session when it opened it (null before any).
    std::shared_ptr<const SessionViews> views() const { return m_views; }

    // Loads clip + model and generates every window, on a worker thread. `done` runs on the GUI
    // thread with the result (the previous session stays if it fails). A long clip is usable
    // (sessionReplaced, `done`) once its first minute is generated; the rest then generates as
    // a background job (continueGeneration), during which edits are refused.
    void open(const ClipSources& sources, const QString& modelPath, uint64_t seed,
              std::function<void(const Status&)> done = {});
    // The open clip again, with another seed, reusing its loaded audio and model.
    void regenerate(uint64_t seed, std::function<void(const Status&)> done = {});
    // Whether part of the clip is not generated yet (its background job runs, or was cancelled).
    bool generationPending() const;
    // Generates what is pending, on the worker (after a cancelled background job).
    void continueGeneration();
    // Opens a project file (or an autosave) the same way.
    void openProject(const QString& path, std::function<void(const Status&)> done = {},
                     bool asRecovery = false);
    // Blocks until the running job ends (tests, quitting).
    void waitForWorker();
    void cancel();

    // Edits (undoable). Each is refused (returns false) while busy or without a session.
    bool resample(const std::vector<int>& windows);
    bool resampleAllUnpinned();
    bool setPinned(const std::vector<int>& windows, bool pinned);
    bool togglePinned(const std::vector<int>& windows);
    bool setToken(int window, int code);
    bool applyTake(int window, const Take& take);
    bool setSampling(int begin, int end, const SamplingParams& params);
    // Steering by intent over windows [begin, end): each window keeps its other sampling
    // settings and gets `strengths` (SamplingParams::steer), so its code is derived again with
    // the same seed from the reweighted distribution; with `redraw` the unpinned windows also
    // get new seeds (a fresh draw). Pinned windows keep their codes.
    static EditOperation steerOperation(int begin, int end,
                                        const std::array<double, kIntents>& strengths, bool redraw);
    // Intensity and smoothing (MotionAdjustment): replaces the session's list.
    static EditOperation adjustmentsOperation(std::vector<MotionAdjustment> adjustments);
    // Any edit operation as one undoable edit.
    bool edit(const QString& text, EditOperation operation);

    // A dialog's live changes (IntensityDialog, SteerDialog): beginLiveEdit takes a snapshot,
    // liveEdit applies operations to the session at once (the views follow; no undo step
    // each), commitLiveEdit makes all of them one undo step (none when nothing changed) and
    // cancelLiveEdit restores the snapshot exactly. Refused while busy or without a session.
    bool beginLiveEdit();
    bool liveEdit(const EditOperation& operation);
    void commitLiveEdit(const QString& text);
    void cancelLiveEdit();
    // The listener's motion frame at the middle of `window` were `take` chosen there, without
    // an edit: the session is left exactly as it was. Empty while busy, without a session or
    // for a window outside the clip.
    std::optional<MotionFrame> previewTake(int window, const Take& take);

    Status save(const QString& path);
    Status writeAutosave(const QString& path) const;
    // Exports need every window: an error naming the pending ones otherwise.
    Status checkWholeClip() const;
    Status exportFlameJson(const QString& path);
    Status exportNpy(const QString& path);
    // On the face the listener view shows (the proxy head when none is set yet).
    Status exportGltf(const QString& path);
    Status exportLiveLinkCsv(const QString& path);
    // Runs `work` on the worker thread (progress, Cancel; edits are refused meanwhile) for jobs
    // that do not replace the session (video export, tracking); `done` runs on the GUI thread.
    void runJob(const QString& label, std::function<Status(Progress&)> work,
                std::function<void(const Status&)> done);

    // Called by the undo commands.
    void notifyTokensChanged(const std::vector<int>& windows);
    void applyFace(const QString& face);
    std::shared_ptr<const FaceModel> exportFace() const;

Q_SIGNALS:
    void sessionReplaced();
    // The token track changed (these windows' codes; pins/probabilities may have changed
    // anywhere): the motion must be fetched again.
    void tokensChanged(const std::vector<int>& windows);
    void busyChanged(bool busy);
    void progressChanged(int percent, const QString& stage);
    void modifiedChanged(bool modified);
    // The background job of a long clip ended: the whole clip is generated, or (cancelled) part
    // of it is still pending.
    void generationPendingChanged(bool pending);
    // The speech cues of the clip were found (views()->cues), after the session was shown.
    void cuesFound();
    // setFace, or its undo/redo, changed the face: the view loads it. (A project that opens
    // with its own face only emits sessionReplaced: the view compares face() then.)
    void faceChanged(const QString& face);

private:
    void runWorker(const QString& label, std::function<Status(Progress&)> work,
                   std::function<void(const Status&)> finished);
    void openSession(const ClipSources& sources, std::shared_ptr<const Clip> loaded,
                     std::shared_ptr<const ModelBundle> loadedBundle, const QString& modelPath,
                     uint64_t seed, std::function<void(const Status&)> done);

    std::unique_ptr<Session> m_session;
    QUndoStack m_undo;
    QString m_projectPath;
    QString m_face = QStringLiteral("proxy");
    std::shared_ptr<const FaceModel> m_viewFace;
    std::optional<TrackState> m_liveBefore;  // a live edit's snapshot (beginLiveEdit)
    std::shared_ptr<const SessionViews> m_views;
    QThread* m_worker = nullptr;
    std::shared_ptr<CallbackProgress> m_progress;
};

}  // namespace ls::studio
