#pragma once

#include <vector>

#include <QObject>

#include "core/eval/cuemarks.h"
#include "core/motion/motionsequence.h"

namespace ls::widgets {
class SynchronyPlots;
class TimeAxis;
}  // namespace ls::widgets

namespace ls::studio {

class ListenerView;
class StudioDocument;

// The synchrony panel: the speaker's and the listener's lip curvature and nod series, the
// rolling PCC and TLCC of lip curvature, the ground truth's curves, and each speech cue's answer.
// The one place that derives them: from what the worker measured when the session opened, and
// afterwards re-posing only the frames whose motion changed. Listens to the document and the
// listener view (a new face re-measures lip curvature).
class SynchronyView final : public QObject {
    Q_OBJECT
public:
    SynchronyView(StudioDocument* document, ListenerView* listener, widgets::TimeAxis* axis,
                  QWidget* parent);

    widgets::SynchronyPlots* plots() const { return m_plots; }
    // The open clip's speech cues (pauses, laughs).
    const std::vector<SpeechCue>& cues() const { return m_cues; }

Q_SIGNALS:
    void cuesChanged();

private:
    void onSessionReplaced();
    void onFaceReplaced();
    void refresh();

    StudioDocument* m_doc;
    ListenerView* m_listener;
    widgets::SynchronyPlots* m_plots = nullptr;
    // The speaker's series are fixed per clip; the listener's lip curvature is re-measured only
    // where the motion changed since m_lastMotion.
    std::vector<double> m_speakerLip, m_speakerNod, m_listenerLip, m_truthLip, m_truthNod;
    std::vector<SpeechCue> m_cues;
    MotionMatrix m_lastMotion;
};

}  // namespace ls::studio
