#include "core/inspect/codesummary.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "core/face/facemeasures.h"
#include "core/model/codebook.h"

namespace ls {

namespace {

template <typename V>
double mean(const V& v) {
    return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}
template <typename V>
double range(const V& v) {
    if (v.empty())
        return 0.0;
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return *hi - *lo;
}

}  // namespace

std::string codeLabel(const CodeSummary& s, const LabelThresholds& t) {
    std::vector<std::string> tags;
    if (s.pitchRange >= t.nodPitchRange && s.pitchSpeed >= t.nodPitchSpeed)
        tags.push_back("nod");
    if (s.lipDelta >= t.smileDelta)
        tags.push_back("smile onset");
    else if (s.lipDelta <= -t.smileDelta)
        tags.push_back("smile fades");
    else if (s.lipMean >= t.smileMean)
        tags.push_back("smile");
    else if (s.lipMean <= -t.smileMean)
        tags.push_back("frown");
    if (s.jawMean >= t.jawOpenMean)
        tags.push_back("mouth open");
    else if (s.jawRange >= t.jawMoveRange)
        tags.push_back("mouth moves");
    if (s.yawRange >= t.turnYawRange)
        tags.push_back("head turn");
    if (s.pitchMean >= t.tiltPitchMean)
        tags.push_back("head down");
    else if (s.pitchMean <= -t.tiltPitchMean)
        tags.push_back("head up");
    if (tags.empty()) {
        const bool still = s.pitchRange < t.stillPitchRange && s.jawRange < t.stillJawRange &&
                           s.lipRange < t.stillLipRange;
        return still ? "still" : "hold";
    }
    if (tags.size() > 2)
        tags.resize(2);
    return tags.size() == 1 ? tags[0] : tags[0] + " + " + tags[1];
}

void relabelAgainstCodebook(std::vector<CodeSummary>& summaries, const LabelThresholds& t) {
    if (summaries.size() < 4)
        return;
    auto quantiles = [&](double CodeSummary::*field) {
        std::vector<double> v;
        for (const CodeSummary& s : summaries)
            v.push_back(s.*field);
        std::sort(v.begin(), v.end());
        auto at = [&](double q) { return v[size_t(std::lround(q * double(v.size() - 1)))]; };
        return std::array<double, 3>{at(t.relativeLow), at(0.5), at(t.relativeHigh)};
    };
    const auto pitch = quantiles(&CodeSummary::pitchMean);
    const auto lip = quantiles(&CodeSummary::lipMean);
    const auto jaw = quantiles(&CodeSummary::jawMean);
    for (CodeSummary& s : summaries) {
        std::vector<std::string> tags;
        const std::string motion = codeLabel(s, t);
        if (motion != "still" && motion != "hold")
            tags.push_back(motion);
        auto relative = [&](double v, const std::array<double, 3>& q, double floor,
                            const char* high, const char* low) {
            const char* tag = nullptr;
            if (v >= q[2] && v - q[1] >= floor)
                tag = high;
            else if (low && v <= q[0] && q[1] - v >= floor)
                tag = low;
            if (tag && motion.find(tag) == std::string::npos)  // the motion tags may hold it
                tags.push_back(tag);
        };
        relative(s.pitchMean, pitch, t.relativeFloorPitch, "head down", "head up");
        relative(s.lipMean, lip, t.relativeFloorLip, "smile", "lips down");
        relative(s.jawMean, jaw, t.relativeFloorJaw, "mouth open", nullptr);
        if (tags.empty())
            continue;
        // Motion tags already hold up to two; keep at most two in all.
        std::string label;
        int n = 0;
        for (const std::string& tag : tags) {
            if (n == 2 || (tag == motion && tag.find(" + ") != std::string::npos && n > 0))
                break;
            label += (label.empty() ? "" : " + ") + tag;
            n += tag.find(" + ") != std::string::npos ? 2 : 1;
        }
        s.label = label;
    }
}

Result<CodeSummary> summariseSnippet(const MotionSequence& snippet, const FaceModel& face,
                                     const LabelThresholds& thresholds) {
    CodeSummary s;
    const int frames = snippet.frames();
    if (frames == 0)
        return s;
    LS_ASSIGN_OR_RETURN(std::vector<double> lip, lipCurvatureSeries(face, snippet));
    const MotionSequence neutral(1, snippet.fps());
    LS_ASSIGN_OR_RETURN(std::vector<double> lip0, lipCurvatureSeries(face, neutral));
    for (double& v : lip)
        v -= lip0[0];
    std::vector<double> jaw(static_cast<size_t>(frames)), yaw(static_cast<size_t>(frames));
    for (int t = 0; t < frames; ++t) {
        jaw[size_t(t)] = snippet.data()(t, kJawOffset);
        yaw[size_t(t)] = snippet.headEuler(t).yaw;
    }
    const std::vector<double> pitch = nodSeries(snippet);
    const std::vector<double> speed = nodVelocitySeries(snippet);
    s.jawMean = mean(jaw);
    s.jawRange = range(jaw);
    s.lipMean = mean(lip);
    s.lipRange = range(lip);
    const int w = std::min(frames, 8);  // one token window
    s.lipDelta = std::accumulate(lip.end() - w, lip.end(), 0.0) / w -
                 std::accumulate(lip.begin(), lip.begin() + w, 0.0) / w;
    s.pitchMean = mean(pitch);
    s.pitchRange = range(pitch);
    for (double v : speed)
        s.pitchSpeed = std::max(s.pitchSpeed, std::abs(v));
    s.yawRange = range(yaw);
    std::vector<double> meanAbs(kExpressionDims, 0.0), meanSigned(kExpressionDims, 0.0);
    double energy = 0;
    for (int t = 0; t < frames; ++t)
        for (int c = 0; c < kExpressionDims; ++c) {
            const double v = snippet.data()(t, c);
            meanAbs[size_t(c)] += std::abs(v) / frames;
            meanSigned[size_t(c)] += v / frames;
            energy += v * v;
        }
    s.expressionEnergy = std::sqrt(energy / (double(frames) * kExpressionDims));
    std::vector<int> order(kExpressionDims);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return meanAbs[size_t(a)] > meanAbs[size_t(b)]; });
    for (int i = 0; i < 3; ++i) {
        s.dominant.push_back(order[size_t(i)]);
        s.dominantValue.push_back(meanSigned[size_t(order[size_t(i)])]);
    }
    s.label = codeLabel(s, thresholds);
    return s;
}

Result<std::vector<MotionSequence>> decodeCodeSnippets(const ModelBundle& bundle) {
    const int k = bundle.config().vq.codebookSize;
    const int run = bundle.config().vq.tokensPerSpan();
    std::vector<std::vector<int>> runs(static_cast<size_t>(k));
    for (int c = 0; c < k; ++c)
        runs[size_t(c)].assign(size_t(run), c);
    return decodeTokenBatch(bundle, runs, false);
}

Result<std::vector<CodeSummary>> summariseCodes(const ModelBundle& bundle, const FaceModel& face,
                                                std::vector<MotionSequence>* snippets,
                                                const LabelThresholds& thresholds) {
    const int k = bundle.config().vq.codebookSize;
    LS_ASSIGN_OR_RETURN(std::vector<MotionSequence> normalised, decodeCodeSnippets(bundle));
    // Re-encode all snippets in one batch: back to back, each is one encoder span.
    const int span = bundle.config().vq.spanFrames;
    MotionMatrix all(static_cast<Eigen::Index>(k) * span, kMotionDims);
    for (int c = 0; c < k; ++c)
        all.middleRows(Eigen::Index(c) * span, span) = normalised[size_t(c)].data().topRows(span);
    LS_ASSIGN_OR_RETURN(std::vector<int> again,
                        encodeMotion(bundle, MotionSequence(std::move(all), kDefaultFps), true));
    const int perCode = span / kWindowFrames;
    std::vector<CodeSummary> out;
    out.reserve(size_t(k));
    std::vector<MotionSequence> raw;
    raw.reserve(size_t(k));
    for (int c = 0; c < k; ++c) {
        MotionSequence denormalised = normalised[size_t(c)];
        bundle.listenerStats().denormalize(denormalised.data());
        LS_ASSIGN_OR_RETURN(CodeSummary s, summariseSnippet(denormalised, face, thresholds));
        s.code = c;
        const auto first = again.begin() + std::ptrdiff_t(c) * perCode;
        s.roundTrip = double(std::count(first, first + perCode, c)) / double(perCode);
        out.push_back(std::move(s));
        raw.push_back(std::move(denormalised));
    }
    relabelAgainstCodebook(out, thresholds);
    if (snippets)
        *snippets = std::move(raw);
    return out;
}

double roundTripRate(const std::vector<CodeSummary>& summaries) {
    if (summaries.empty())
        return 0.0;
    int n = 0;
    for (const CodeSummary& s : summaries)
        n += s.roundTrip > 0.5 ? 1 : 0;
    return double(n) / double(summaries.size());
}

}  // namespace ls
