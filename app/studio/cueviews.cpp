#include "app/studio/cueviews.h"

#include <QCoreApplication>

namespace ls::studio {

namespace {

QString tr(const char* text) {
    return QCoreApplication::translate("CueViews", text);
}

QString at(int frame, double fps) {
    return QString::number(frame / fps, 'f', 2) + QStringLiteral(" s");
}

QString responseLabel(CueResponse r) {
    switch (r) {
        case CueResponse::Nod:
            return tr("nod");
        case CueResponse::MirrorSmile:
            return tr("smile");
        case CueResponse::BrowRaise:
            return tr("brow raise");
    }
    return QString();
}

}  // namespace

std::vector<widgets::CueMarker> cueMarkers(const std::vector<SpeechCue>& cues, double fps) {
    std::vector<widgets::CueMarker> out;
    for (const SpeechCue& c : cues) {
        widgets::CueMarker m;
        m.frame = c.frame;
        m.endFrame = c.endFrame;
        const QString span = at(c.frame, fps) + QStringLiteral(" \u2013 ") + at(c.endFrame, fps);
        if (c.type == "pause_onset") {
            m.kind = widgets::CueMarker::Kind::Pause;
            m.tip = tr("Pause %1: a listener nods (or smiles, raises the brows) here").arg(span);
        } else if (c.type == "laugh") {
            m.kind = widgets::CueMarker::Kind::Laugh;
            m.tip = tr("Laugh %1: a listener smiles back").arg(span);
        } else {
            m.kind = widgets::CueMarker::Kind::Emphasis;
            m.tip = tr("Emphasis at %1").arg(at(c.frame, fps));
        }
        out.push_back(std::move(m));
    }
    return out;
}

CueAnswers cueAnswers(const std::vector<SpeechCue>& cues, const MotionSequence& listener) {
    CueAnswers a;
    const std::vector<CueVerdict> verdicts = judgeCues(cues, listener);
    const double fps = listener.fps() > 0 ? listener.fps() : 30.0;
    for (const CueVerdict& v : verdicts) {
        if (!v.scored || v.expected.empty())
            continue;
        widgets::CueGlyph g;
        g.frame = v.cue.frame;
        g.responded = v.responded;
        const QString what = v.cue.type == "laugh" ? tr("Laugh at %1").arg(at(v.cue.frame, fps))
                                                   : tr("Pause at %1").arg(at(v.cue.frame, fps));
        if (!v.responded)
            g.tip = tr("%1: no response").arg(what);
        else if (v.latency >= 0)
            g.tip = tr("%1: answered with a %2 after %3 frames (%4)")
                        .arg(what, responseLabel(v.response))
                        .arg(v.latency)
                        .arg(at(v.latency, fps));
        else  // big enough, but its onset test never fired (a slow response)
            g.tip = tr("%1: answered with a %2").arg(what, responseLabel(v.response));
        (v.cue.type == "laugh" ? a.laughs : a.pauses).push_back(std::move(g));
    }
    a.pauseTally = tallyCues(verdicts, "pause_onset");
    a.laughTally = tallyCues(verdicts, "laugh");
    // ", typically 0.57 s after": the answers' median onset, what an animator times by.
    auto typically = [fps](const CueTally& t) {
        return t.medianLatency >= 0 ? tr(", typically %1 after").arg(at(t.medianLatency, fps))
                                    : QString();
    };
    if (a.pauseTally.scored > 0)
        a.pauseCounter = tr("responds to %1 of %2 pauses (%3 nods)")
                             .arg(a.pauseTally.responded)
                             .arg(a.pauseTally.scored)
                             .arg(a.pauseTally.nods) +
                         typically(a.pauseTally);
    if (a.laughTally.scored > 0)
        a.laughCounter = tr("smiles back at %1 of %2 laughs")
                             .arg(a.laughTally.responded)
                             .arg(a.laughTally.scored) +
                         typically(a.laughTally);
    return a;
}

}  // namespace ls::studio
