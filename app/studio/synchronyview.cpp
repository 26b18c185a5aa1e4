#include "app/studio/synchronyview.h"

#include "app/studio/cueviews.h"
#include "app/studio/listenerview.h"
#include "app/studio/sessionviews.h"
#include "app/studio/studiodocument.h"
#include "core/face/facemeasures.h"
#include "core/metrics/synchrony.h"
#include "widgets/plots/rollingpearson.h"
#include "widgets/plots/synchronyplots.h"

namespace ls::studio {

namespace {

constexpr int kRollingWindow = 90;  // frames (3 s) for the rolling PCC
constexpr int kMaxLag = 60;         // TLCC lags, frames

}  // namespace

SynchronyView::SynchronyView(StudioDocument* document, ListenerView* listener,
                             widgets::TimeAxis* axis, QWidget* parent)
    : QObject(parent), m_doc(document), m_listener(listener) {
    m_plots = new widgets::SynchronyPlots(axis, parent);
    m_plots->setMinimumHeight(180);
    connect(m_doc, &StudioDocument::sessionReplaced, this, &SynchronyView::onSessionReplaced);
    connect(m_doc, &StudioDocument::tokensChanged, this, &SynchronyView::refresh);
    connect(m_doc, &StudioDocument::cuesFound, this, [this]() {
        m_cues = m_doc->views()->cues;
        Q_EMIT cuesChanged();
        refresh();
    });
    connect(m_listener, &ListenerView::faceReplaced, this, &SynchronyView::onFaceReplaced);
}

void SynchronyView::onSessionReplaced() {
    Session* s = m_doc->session();
    const FaceModel& face = *m_listener->face();
    // The worker that opened the session measured the series, unless the face changed since.
    const std::shared_ptr<const SessionViews> views = m_doc->views();
    const bool fresh =
        views && views->face == &face && int(views->listenerLip.size()) == s->motion().frames();
    const SessionViews measured = fresh ? SessionViews{} : computeSessionViews(*s, face);
    const SessionViews& v = fresh ? *views : measured;
    m_speakerLip = v.speakerLip;
    m_speakerNod = v.speakerNod;
    m_truthLip = v.truthLip;
    m_truthNod = v.truthNod;
    m_cues = v.cues;
    m_plots->setGroundTruth(m_truthLip, m_truthNod);
    // refresh re-poses only frames that differ from m_lastMotion: none here.
    m_listenerLip = v.listenerLip;
    m_lastMotion = s->motion().data();
    Q_EMIT cuesChanged();
    refresh();
}

void SynchronyView::onFaceReplaced() {
    const Clip& clip = m_doc->session()->clip();
    const FaceModel& face = *m_listener->face();
    // Lip curvature is measured on the face's landmarks; the nod series does not depend on it.
    m_speakerLip =
        clip.speakerMotion ? lipCurvatureOrFlat(face, *clip.speakerMotion) : std::vector<double>{};
    m_truthLip =
        clip.groundTruth ? lipCurvatureOrFlat(face, *clip.groundTruth) : std::vector<double>{};
    m_plots->setGroundTruth(m_truthLip, m_truthNod);
    m_listenerLip.clear();
    refresh();
}

void SynchronyView::refresh() {
    Session* s = m_doc->session();
    if (!s)
        return;
    const FaceModel& face = *m_listener->face();
    const MotionSequence& motion = s->motion();
    const int frames = motion.frames();
    if (int(m_listenerLip.size()) != frames || m_lastMotion.rows() != frames) {
        m_listenerLip = lipCurvatureOrFlat(face, motion);
    } else {
        MotionFrame row;
        for (int t = 0; t < frames; ++t) {
            if (motion.data().row(t) == m_lastMotion.row(t))
                continue;
            row = motion.data().row(t);
            row.segment<3>(kRotationOffset).setZero();
            m_listenerLip[size_t(t)] = lipCurvature(face.poseLandmarks(row.data()));
        }
    }
    m_lastMotion = motion.data();
    const std::vector<double> listenerNod = nodSeries(motion);
    m_plots->setLipCurvature(m_speakerLip, m_listenerLip);
    m_plots->setNod(m_speakerNod, listenerNod);
    const CueAnswers answers = cueAnswers(m_cues, motion);
    m_plots->setCueResponses(widgets::SynchronyPlots::Nod, answers.pauses, answers.pauseCounter);
    m_plots->setCueResponses(widgets::SynchronyPlots::LipCurvature, answers.laughs,
                             answers.laughCounter);
    if (!m_speakerLip.empty()) {
        m_plots->setRollingPcc(widgets::rollingPearson(m_speakerLip, m_listenerLip, kRollingWindow),
                               kRollingWindow, tr("lip curvature"));
        m_plots->setTlcc(tlcc(m_speakerLip, m_listenerLip, kMaxLag), tr("lip curvature"));
    } else {
        m_plots->setRollingPcc({}, kRollingWindow);
        m_plots->setTlcc({});
    }
}

}  // namespace ls::studio
