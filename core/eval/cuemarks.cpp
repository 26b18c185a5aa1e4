#include "core/eval/cuemarks.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace ls {

namespace {

int toFrame(double seconds, double fps) {
    return int(std::lround(seconds * fps));
}

}  // namespace

std::vector<SpeechCue> speechCues(const SpeechAnalysis& speech, double fps) {
    std::vector<SpeechCue> cues;
    for (const auto& [onset, end] : speech.pauses)
        cues.push_back({"pause_onset", toFrame(onset, fps),
                        std::max(toFrame(end, fps), toFrame(onset, fps) + 1)});
    for (const SpeechAnalysis::Laugh& l : speech.laughs)
        cues.push_back({"laugh", toFrame(l.start, fps),
                        std::max(toFrame(l.end, fps), toFrame(l.start, fps) + 1)});
    for (const AnalysedSyllable& s : speech.syllables)
        if (s.emphasis)
            cues.push_back({"emphasis", toFrame(s.peakTime, fps),
                            std::max(toFrame(s.end, fps), toFrame(s.peakTime, fps) + 1)});
    std::stable_sort(cues.begin(), cues.end(),
                     [](const SpeechCue& a, const SpeechCue& b) { return a.frame < b.frame; });
    return cues;
}

double CueJudgeOptions::threshold(CueResponse response) const {
    switch (response) {
        case CueResponse::Nod:
            return nodThreshold;
        case CueResponse::MirrorSmile:
            return smileThreshold;
        case CueResponse::BrowRaise:
            return browThreshold;
    }
    return nodThreshold;
}

std::vector<CueResponse> expectedResponses(const std::string& cueType) {
    if (cueType == "pause_onset")
        return {CueResponse::Nod, CueResponse::MirrorSmile, CueResponse::BrowRaise};
    if (cueType == "laugh")
        return {CueResponse::MirrorSmile};
    return {};
}

std::vector<CueVerdict> judgeCues(const std::vector<SpeechCue>& cues,
                                  const MotionSequence& listener, const CueJudgeOptions& options) {
    std::vector<ResponseSignals> signals;
    for (CueResponse r : cueResponses())
        signals.push_back(responseSignals(listener, r, options.measure));
    std::vector<CueVerdict> out;
    out.reserve(cues.size());
    for (const SpeechCue& cue : cues) {
        CueVerdict v;
        v.cue = cue;
        v.expected = expectedResponses(cue.type);
        v.scored = cue.frame >= 0 && cue.frame + options.measure.windowFrames <= listener.frames();
        double best = -1;
        for (CueResponse r : v.expected) {
            if (!v.scored)
                break;
            const ResponseSignals& s = signals[size_t(r)];
            const double size = responseSize(s, r, cue.frame, options.measure);
            if (!std::isfinite(size))
                continue;
            const double thr = options.threshold(r);
            const double relative = size / thr;
            if (relative > best) {
                best = relative;
                v.response = r;
                v.size = size;
                v.latency =
                    size > thr ? responseLatency(s, r, cue.frame, thr, options.measure) : -1;
            }
        }
        v.responded = v.scored && best > 1.0;
        out.push_back(std::move(v));
    }
    return out;
}

CueTally tallyCues(const std::vector<CueVerdict>& verdicts, const std::string& type) {
    CueTally t;
    std::vector<int> latencies;
    for (const CueVerdict& v : verdicts) {
        if (v.cue.type != type || !v.scored)
            continue;
        ++t.scored;
        if (v.responded) {
            ++t.responded;
            if (v.response == CueResponse::Nod)
                ++t.nods;
            if (v.latency >= 0)
                latencies.push_back(v.latency);
        }
    }
    if (!latencies.empty()) {
        const auto middle = latencies.begin() + std::ptrdiff_t((latencies.size() - 1) / 2);
        std::nth_element(latencies.begin(), middle, latencies.end());
        t.medianLatency = *middle;
    }
    return t;
}

}  // namespace ls
