#include "app/studio/sessionviews.h"

#include "core/face/facemeasures.h"
#include "core/synth/speechanalysis.h"

namespace ls::studio {

std::vector<SpeechCue> findCues(const Clip& clip) {
    return speechCues(analyseSpeech(clip.audio), kDefaultFps);
}

std::vector<double> lipCurvatureOrFlat(const FaceModel& face, const MotionSequence& motion) {
    auto lip = lipCurvatureSeries(face, motion);
    return lip.ok() ? *std::move(lip) : std::vector<double>(size_t(motion.frames()), 0.0);
}

SessionViews computeSessionViews(Session& session, const FaceModel& face, bool withCues) {
    SessionViews v;
    v.face = &face;
    const Clip& clip = session.clip();
    // Shares the clip's samples (the pyramid keeps the clip alive).
    const std::shared_ptr<const Clip> shared = session.sharedClip();
    v.waveform = std::make_shared<const WaveformPyramid>(
        std::shared_ptr<const AudioBuffer>(shared, &shared->audio));
    if (clip.speakerMotion) {
        v.speakerLip = lipCurvatureOrFlat(face, *clip.speakerMotion);
        v.speakerNod = nodSeries(*clip.speakerMotion);
    }
    if (clip.groundTruth) {
        v.truthLip = lipCurvatureOrFlat(face, *clip.groundTruth);
        v.truthNod = nodSeries(*clip.groundTruth);
    }
    v.listenerLip = lipCurvatureOrFlat(face, session.motion());
    if (withCues) {
        v.cues = findCues(clip);
        v.cuesFound = true;
    }
    return v;
}

}  // namespace ls::studio
