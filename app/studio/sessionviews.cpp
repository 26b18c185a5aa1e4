#include "app/studio/sessionviews.h"

#include "core/face/facemeasures.h"
#include "core/synth/speechanalysis.h"

namespace ls::studio {

SessionViews computeSessionViews(Session& session, const FaceModel& face) {
    SessionViews v;
    v.face = &face;
    const Clip& clip = session.clip();
    v.waveform = std::make_shared<const WaveformPyramid>(clip.audio);
    auto lipOf = [&face](const MotionSequence& m) {
        auto lip = lipCurvatureSeries(face, m);
        return lip.ok() ? *lip : std::vector<double>(size_t(m.frames()), 0.0);
    };
    if (clip.speakerMotion) {
        v.speakerLip = lipOf(*clip.speakerMotion);
        v.speakerNod = nodSeries(*clip.speakerMotion);
    }
    if (clip.groundTruth) {
        v.truthLip = lipOf(*clip.groundTruth);
        v.truthNod = nodSeries(*clip.groundTruth);
    }
    v.listenerLip = lipOf(session.motion());
    v.cues = speechCues(analyseSpeech(clip.audio),
                        session.motion().fps() > 0 ? session.motion().fps() : kDefaultFps);
    return v;
}

}  // namespace ls::studio
