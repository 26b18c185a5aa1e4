#include "app/studio/listenerview.h"

#include <algorithm>
#include <cmath>

#include <QFileDialog>

#include "app/studio/playback.h"
#include "app/studio/studiodocument.h"
#include "app/studio/studiostatusbar.h"
#include "core/face/flamemodel.h"
#include "core/face/proxyhead.h"
#include "core/model/tokenpick.h"
#include "widgets/mesh/meshview.h"

namespace ls::studio {

namespace {

Result<std::shared_ptr<FaceModel>> loadFace(const QString& face) {
    if (face == QLatin1String("proxy"))
        return std::shared_ptr<FaceModel>(std::make_shared<ProxyHead>());
    LS_ASSIGN_OR_RETURN(auto flame, FlameModel::load(face.toStdString()));
    return std::shared_ptr<FaceModel>(std::move(flame));
}

}  // namespace

ListenerView::ListenerView(StudioDocument* document, Playback* playback, StudioStatusBar* status,
                           QWidget* parent)
    : QObject(parent), m_doc(document), m_playback(playback), m_status(status) {
    m_face = std::make_shared<ProxyHead>();
    m_doc->setViewFace(m_face);
    m_mesh = new widgets::MeshView(parent);
    m_mesh->setMinimumSize(320, 240);
    m_mesh->setMesh(m_face->triangles(), m_face->vertexColors(), m_face->neutral());

    connect(m_doc, &StudioDocument::sessionReplaced, this, [this]() {
        showFace(m_doc->face());  // a project brings its own face
        m_previewing = false;
        pose(0);
        m_mesh->frameHead();
    });
    connect(m_doc, &StudioDocument::faceChanged, this, &ListenerView::onFaceChanged);
    // An edit shows the new motion at the play position, even over a preview of the old one.
    connect(m_doc, &StudioDocument::tokensChanged, this, [this]() { pose(m_playback->frame()); });
    connect(m_playback, &Playback::positionChanged, this, &ListenerView::poseAt);
    connect(m_playback, &Playback::frameChanged, this, [this](int frame) {
        // While playing, positionChanged poses at the display rate.
        if (!m_playback->isPlaying())
            poseAt(frame);
    });
    connect(m_playback, &Playback::playingChanged, this, [this](bool playing) {
        if (!playing)
            poseAt(m_playback->frame());  // stop on the frame shown everywhere else
    });
}

void ListenerView::poseAt(double frame) {
    if (!m_previewing)
        pose(frame);
}

void ListenerView::pose(double position) {
    Session* s = m_doc->session();
    if (!s)
        return;
    const MotionSequence& motion = s->motion();
    const int frame = int(std::floor(position));
    if (frame < 0 || frame >= motion.frames())
        return;
    const int next = std::min(frame + 1, motion.frames() - 1);
    const float w = float(position - frame);
    if (w > 0 && next != frame) {
        m_poseRow = (1.0f - w) * motion.data().row(frame) + w * motion.data().row(next);
        m_face->pose(m_poseRow.data(), m_posed);
    } else {
        m_face->pose(motion.data().row(frame).data(), m_posed);
    }
    m_mesh->setVertices(m_posed);
    const Clip& clip = s->clip();
    if (m_mesh->ghostVisible() && clip.groundTruth && frame < clip.groundTruth->frames()) {
        Vertices ghost;
        m_face->pose(clip.groundTruth->data().row(frame).data(), ghost);
        m_mesh->setGhostVertices(ghost);
    }
    const int window = std::min(frame / kWindowFrames, s->windowCount() - 1);
    const TokenEntry& e = s->tokens()[size_t(window)];
    const int faces = s->bundle().config().vq.faceCodes;
    if (faces > 0 && e.code >= 0) {
        // Factored codes: the head and face parts, each with its own probability (the pair's is
        // their product, and small by construction).
        const std::vector<float> p = s->distribution(window);
        const CodeMarginals m = codeMarginals(p.data(), int(p.size()), faces, e.code);
        m_mesh->setOverlayText(tr("window %1  code %2 = head %3 (p %4) x face %5 (p %6)%7")
                                   .arg(window)
                                   .arg(e.code)
                                   .arg(e.code / faces)
                                   .arg(m.head, 0, 'f', 2)
                                   .arg(e.code % faces)
                                   .arg(m.face, 0, 'f', 2)
                                   .arg(e.pinned ? tr("  pinned") : QString()));
        return;
    }
    m_mesh->setOverlayText(tr("window %1  code %2  p %3%4")
                               .arg(window)
                               .arg(e.code)
                               .arg(e.probability, 0, 'f', 2)
                               .arg(e.pinned ? tr("  pinned") : QString()));
}

void ListenerView::setGhostVisible(bool visible) {
    m_mesh->setGhostVisible(visible);
    pose(m_playback->frame());
}

void ListenerView::showPreview(const float* frame, const QString& overlay) {
    m_previewing = true;
    m_face->pose(frame, m_posed);
    m_mesh->setVertices(m_posed);
    m_mesh->setOverlayText(overlay);
}

void ListenerView::endPreview() {
    m_previewing = false;
    pose(m_playback->frame());
}

bool ListenerView::useFace(const QString& path, bool quiet) {
    if (path != m_faceName) {
        auto face = loadFace(path);
        if (!face.ok()) {
            m_status->reportProblem(tr("Cannot use face"),
                                    QString::fromStdString(face.error().message), quiet);
            return false;
        }
        installFace(*face, path);
        if (m_doc->hasSession())
            onFaceReplaced();
    }
    // The document records it; its faceChanged finds this face already shown.
    m_doc->setFace(m_faceName);
    return true;
}

void ListenerView::showChooseFaceDialog() {
    const QString path = QFileDialog::getOpenFileName(
        m_mesh->window(), tr("Choose face"), QString(),
        tr("FLAME model converted by scripts/flame_to_npz.py (*.npz);;All files (*)"));
    if (!path.isEmpty())
        useFace(path);
}

void ListenerView::showFace(const QString& face) {
    m_faceProblem.clear();
    if (face == m_faceName)
        return;
    auto loaded = loadFace(face);
    if (loaded.ok()) {
        installFace(*loaded, face);
        return;
    }
    m_faceProblem = QString::fromStdString(loaded.error().message);
    if (m_faceName != QLatin1String("proxy"))
        installFace(std::make_shared<ProxyHead>(), QStringLiteral("proxy"));
}

void ListenerView::installFace(std::shared_ptr<FaceModel> face, const QString& name) {
    m_face = std::move(face);
    m_faceName = name;
    m_doc->setViewFace(m_face);
    m_mesh->setMesh(m_face->triangles(), m_face->vertexColors(), m_face->neutral());
}

void ListenerView::onFaceChanged(const QString& face) {
    const QString shown = m_faceName;
    showFace(face);
    if (!m_faceProblem.isEmpty())
        m_status->reportProblem(tr("Cannot use face"), m_faceProblem, true);
    if (m_faceName != shown && m_doc->hasSession())
        onFaceReplaced();
}

void ListenerView::onFaceReplaced() {
    Q_EMIT faceReplaced();
    pose(m_playback->frame());
    m_mesh->frameHead();
}

void ListenerView::reportFaceProblem(bool quiet) {
    if (m_faceProblem.isEmpty())
        return;
    m_status->reportProblem(
        tr("Face not found"),
        tr("%1\nThe performance is shown on the proxy head; the project still names its "
           "face, so saving keeps it. Choose File > Choose Face to replace it.")
            .arg(m_faceProblem),
        quiet);
}

}  // namespace ls::studio
