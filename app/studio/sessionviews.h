#pragma once

#include <memory>
#include <vector>

#include "core/audio/waveformpyramid.h"
#include "core/eval/cuemarks.h"
#include "core/face/facemodel.h"
#include "core/session/session.h"

namespace ls::studio {

// What the window derives from a freshly opened session before showing it: the waveform
// pyramid and the per-frame synchrony series. Computed on the worker that opened the session, so
// the GUI thread only hands them to the widgets (STUDIO.md: the GUI never stalls).
struct SessionViews {
    const FaceModel* face = nullptr;  // identity: the face the lip curvatures were measured on
    std::shared_ptr<const WaveformPyramid> waveform;
    std::vector<double> speakerLip, speakerNod, truthLip, truthNod, listenerLip;
    std::vector<SpeechCue> cues;  // found in the clip's audio (analyseSpeech)
    bool cuesFound = false;       // false: left for later (a long clip's background job)
};

// Decodes the motion if needed (hence not const). Without `withCues` the cues are left empty
// (findCues later).
SessionViews computeSessionViews(Session& session, const FaceModel& face, bool withCues = true);

// The lip curvature the synchrony plots show for `motion` on `face`: lipCurvatureSeries, or a
// flat line (zeros, one per frame) when the face cannot be posed with it.
std::vector<double> lipCurvatureOrFlat(const FaceModel& face, const MotionSequence& motion);

// The speech cues (pauses, laughs) of a clip's audio.
std::vector<SpeechCue> findCues(const Clip& clip);

}  // namespace ls::studio
