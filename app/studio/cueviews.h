#pragma once

#include <QString>

#include <vector>

#include "core/eval/cuemarks.h"
#include "widgets/plots/synchronyplots.h"
#include "widgets/waveform/waveformview.h"

namespace ls::studio {

// The speaker's cues as the waveform row draws them, each named in its tooltip.
std::vector<widgets::CueMarker> cueMarkers(const std::vector<SpeechCue>& cues, double fps);

// What the synchrony panel shows about a performance's answers: glyphs and a counter on the
// nod plot (pause onsets: a nod, or a smile or brow raise instead) and on the lip-curvature
// plot (laughs: a mirror smile).
struct CueAnswers {
    std::vector<widgets::CueGlyph> pauses, laughs;
    // "responds to 9 of 12 pauses (7 nods), typically 0.57 s after", "" if none scored
    QString pauseCounter, laughCounter;
    CueTally pauseTally, laughTally;
};
CueAnswers cueAnswers(const std::vector<SpeechCue>& cues, const MotionSequence& listener);

}  // namespace ls::studio
