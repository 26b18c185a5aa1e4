#pragma once

#include <memory>

#include <QObject>
#include <QString>

#include "app/studio/studiodocument.h"
#include "core/face/facemodel.h"
#include "core/motion/motionsequence.h"

namespace ls::widgets {
class MeshView;
}

namespace ls::studio {

class Playback;
class StudioDocument;
class StudioStatusBar;

// The 3D listener: the face the performance is shown on (the proxy head or a FLAME .npz, as
// the document names it) and its pose at the play position, linear between motion frames so
// playback draws at the display rate. A preview (a take, a code's snippet) holds the view
// until endPreview. Listens to the document and the play clock itself; construct it before
// anything that measures on its face, so that a new session's face is shown first.
class ListenerView final : public QObject {
    Q_OBJECT
public:
    ListenerView(StudioDocument* document, Playback* playback, StudioStatusBar* status,
                 QWidget* parent);

    widgets::MeshView* mesh() const { return m_mesh; }
    // Shared with worker jobs (tracking, video export).
    const std::shared_ptr<FaceModel>& face() const { return m_face; }
    // "proxy" or the FLAME file's path.
    QString faceName() const { return m_faceName; }
    // Shows the performance on `path` ("proxy" or a FLAME .npz) and records it in the document
    // (an undoable edit with a session open). False, with a dialog unless `quiet`, when the
    // file cannot be loaded: the face shown stays.
    bool useFace(const QString& path, bool quiet = false);
    // File > Choose Face: asks for a FLAME .npz and uses it.
    void showChooseFaceDialog();
    // After a project opened: says (dialog unless quiet) when its face could not be loaded.
    void reportFaceProblem(bool quiet);

    // Poses the listener at a (fractional) frame of the session's motion; ignored during a
    // preview or outside the motion.
    void poseAt(double frame);
    void setGhostVisible(bool visible);
    // Shows one motion frame (kMotionDims floats) with an overlay line until endPreview.
    void showPreview(const float* frame, const QString& overlay);
    // Back to the play position.
    void endPreview();
    bool isPreviewing() const { return m_previewing; }

Q_SIGNALS:
    // The face shown changed while a session was open (not when a session opened with its
    // own): what was measured on the old face must be measured again.
    void faceReplaced();

private:
    void pose(double frame);
    void showFace(const QString& face);
    void installFace(std::shared_ptr<FaceModel> face, const QString& name);
    void onFaceChanged(const QString& face);
    // The face shown changed under an open session: re-measure (faceReplaced) and re-pose.
    void onFaceReplaced();

    StudioDocument* m_doc;
    Playback* m_playback;
    StudioStatusBar* m_status;
    widgets::MeshView* m_mesh = nullptr;
    std::shared_ptr<FaceModel> m_face;
    QString m_faceName = QStringLiteral("proxy");
    QString m_faceProblem;
    Vertices m_posed;
    MotionFrame m_poseRow;  // an interpolated frame
    bool m_previewing = false;
};

}  // namespace ls::studio
