#include "core/eval/cueresponse.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/base/rng.h"
#include "core/face/facemeasures.h"

namespace ls {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

int oddWindow(int frames) {
    frames = std::max(frames, 1);
    return frames % 2 == 1 ? frames : frames + 1;
}

// Mean of the baselineFrames before `frame`; the value at `frame` when there are none.
double preCueBaseline(const std::vector<double>& x, int frame, const CueResponseOptions& o) {
    const int lo = std::max(0, frame - std::max(o.baselineFrames, 0));
    if (lo >= frame)
        return x[size_t(frame)];
    double sum = 0;
    for (int t = lo; t < frame; ++t)
        sum += x[size_t(t)];
    return sum / double(frame - lo);
}

bool windowFits(const ResponseSignals& s, int frame, const CueResponseOptions& o) {
    return frame >= 0 && o.windowFrames > 0 &&
           size_t(frame) + size_t(o.windowFrames) <= s.size.size();
}

// The finite observations of one side of an AUC, each tagged with the item (cue or random
// moment) whose bootstrap weight it carries.
struct Pool {
    std::vector<double> value;
    std::vector<int> item;
    void add(double v, int i) {
        if (std::isfinite(v)) {
            value.push_back(v);
            item.push_back(i);
        }
    }
    void sortByValue() {
        std::vector<size_t> order(value.size());
        std::iota(order.begin(), order.end(), size_t(0));
        std::sort(order.begin(), order.end(),
                  [&](size_t a, size_t b) { return value[a] < value[b]; });
        Pool sorted;
        for (size_t k : order)
            sorted.add(value[k], item[k]);
        *this = std::move(sorted);
    }
};

// AUC of `pos` against `neg` (sorted by value) with per-item weights.
double pooledAuc(const Pool& pos, const std::vector<double>& wPos, const Pool& neg,
                 const std::vector<double>& wNeg) {
    std::vector<double> cum(neg.value.size() + 1, 0.0);
    for (size_t k = 0; k < neg.value.size(); ++k)
        cum[k + 1] = cum[k] + wNeg[size_t(neg.item[k])];
    const double totalNeg = cum.back();
    double acc = 0, totalPos = 0;
    for (size_t k = 0; k < pos.value.size(); ++k) {
        const double w = wPos[size_t(pos.item[k])];
        if (w <= 0)
            continue;
        const auto lb = std::lower_bound(neg.value.begin(), neg.value.end(), pos.value[k]);
        const auto ub = std::upper_bound(lb, neg.value.end(), pos.value[k]);
        const double less = cum[size_t(lb - neg.value.begin())];
        const double equal = cum[size_t(ub - neg.value.begin())] - less;
        acc += w * (less + 0.5 * equal);
        totalPos += w;
    }
    return totalPos > 0 && totalNeg > 0 ? acc / (totalPos * totalNeg) : kNaN;
}

// Weighted fraction of a pool's observations above `threshold`.
double fractionAbove(const Pool& p, const std::vector<double>& w, double threshold) {
    double above = 0, total = 0;
    for (size_t k = 0; k < p.value.size(); ++k) {
        const double wk = w[size_t(p.item[k])];
        total += wk;
        above += p.value[k] > threshold ? wk : 0.0;
    }
    return total > 0 ? above / total : kNaN;
}

double pooledMean(const Pool& p, const std::vector<double>& w) {
    double sum = 0, total = 0;
    for (size_t k = 0; k < p.value.size(); ++k) {
        const double wk = w[size_t(p.item[k])];
        sum += wk * p.value[k];
        total += wk;
    }
    return total > 0 ? sum / total : kNaN;
}

double poolQuantile(const Pool& p, const std::vector<double>& w, double q) {
    std::vector<double> weights(p.value.size());
    for (size_t k = 0; k < p.value.size(); ++k)
        weights[k] = w[size_t(p.item[k])];
    return weightedQuantile(p.value, weights, q);
}

// Observations of one method in one row: [sample][cue] sizes and latencies (NaN: no hit; the
// visible ones NaN unless a visible hit), [sample][random moment] sizes.
struct RowObservations {
    std::vector<std::vector<double>> size, latency, visibleLatency, random;
};

// A row being built: its cues (conversation, frame) and random moments.
struct RowPlan {
    CueRow row;
    int cueType = 0, response = 0;
    std::vector<int> cueConv, cueFrame;
    std::vector<int> momentConv, momentFrame;
};

// The figures of one method over the cues `cues` and random moments `moments` (indices into
// the row's lists). `gt`: the GT's observations of the row (for the size ratio).
CueFigures figuresFor(const RowObservations& obs, const RowObservations& gt, double threshold,
                      double visible, const std::vector<int>& cues, const std::vector<int>& moments,
                      const CueResponseOptions& o, uint64_t bootstrapSeed) {
    CueFigures f;
    const int samples = int(obs.size.size());
    f.cues = int(cues.size());
    f.samples = samples;
    f.randomMoments = int(moments.size());
    Pool pos, neg, lat, visLat, gtPos;
    for (int s = 0; s < samples; ++s) {
        for (size_t k = 0; k < cues.size(); ++k) {
            pos.add(obs.size[size_t(s)][size_t(cues[k])], int(k));
            lat.add(obs.latency[size_t(s)][size_t(cues[k])], int(k));
            visLat.add(obs.visibleLatency[size_t(s)][size_t(cues[k])], int(k));
        }
        for (size_t k = 0; k < moments.size(); ++k)
            neg.add(obs.random[size_t(s)][size_t(moments[k])], int(k));
    }
    for (size_t k = 0; k < cues.size(); ++k)
        gtPos.add(gt.size[0][size_t(cues[k])], int(k));
    neg.sortByValue();

    struct Values {
        double auc, hit, falseAlarm, visibleHit, visibleFalseAlarm, latency, visibleLatency,
            relative;
    };
    auto compute = [&](const std::vector<double>& wc, const std::vector<double>& wr) {
        Values v;
        v.auc = pooledAuc(pos, wc, neg, wr);
        v.hit = fractionAbove(pos, wc, threshold);
        v.falseAlarm = fractionAbove(neg, wr, threshold);
        v.visibleHit = fractionAbove(pos, wc, visible);
        v.visibleFalseAlarm = fractionAbove(neg, wr, visible);
        v.latency = poolQuantile(lat, wc, 0.5);
        v.visibleLatency = poolQuantile(visLat, wc, 0.5);
        const double gtMean = pooledMean(gtPos, wc);
        v.relative = gtMean > 0 ? pooledMean(pos, wc) / gtMean : kNaN;
        return v;
    };
    const std::vector<double> onesC(cues.size(), 1.0), onesR(moments.size(), 1.0);
    const Values point = compute(onesC, onesR);
    f.hits = int(
        std::count_if(pos.value.begin(), pos.value.end(), [&](double v) { return v > threshold; }));
    f.latencyQ1 = poolQuantile(lat, onesC, 0.25);
    f.latencyQ3 = poolQuantile(lat, onesC, 0.75);
    f.visibleLatencyQ1 = poolQuantile(visLat, onesC, 0.25);
    f.visibleLatencyQ3 = poolQuantile(visLat, onesC, 0.75);
    f.meanSize = pooledMean(pos, onesC);
    f.meanRandomSize = pooledMean(neg, onesR);
    for (int s = 0; s < samples; ++s) {
        Pool p, n;
        for (size_t k = 0; k < cues.size(); ++k)
            p.add(obs.size[size_t(s)][size_t(cues[k])], int(k));
        for (size_t k = 0; k < moments.size(); ++k)
            n.add(obs.random[size_t(s)][size_t(moments[k])], int(k));
        n.sortByValue();
        f.sampleAuc.push_back(pooledAuc(p, onesC, n, onesR));
    }

    std::vector<double> rAuc, rHit, rFa, rVisHit, rVisFa, rLat, rVisLat, rRel;
    if (o.bootstrap > 0 && !cues.empty()) {
        // The same seeds for every method: paired resamples.
        const Bootstrap bc(int(cues.size()), o.bootstrap, bootstrapSeed);
        const Bootstrap br(int(moments.size()), o.bootstrap, mixSeed(bootstrapSeed, 0x72616e64u));
        for (int r = 0; r < o.bootstrap; ++r) {
            const Values v = compute(bc.weights(r), br.weights(r));
            rAuc.push_back(v.auc);
            rHit.push_back(v.hit);
            rFa.push_back(v.falseAlarm);
            rVisHit.push_back(v.visibleHit);
            rVisFa.push_back(v.visibleFalseAlarm);
            rLat.push_back(v.latency);
            rVisLat.push_back(v.visibleLatency);
            rRel.push_back(v.relative);
        }
    }
    f.hitRate = Bootstrap::interval(point.hit, rHit, o.level);
    f.visibleHitRate = Bootstrap::interval(point.visibleHit, rVisHit, o.level);
    if (int(moments.size()) >= o.minRandomMoments) {
        f.auc = Bootstrap::interval(point.auc, rAuc, o.level);
        f.falseAlarmRate = Bootstrap::interval(point.falseAlarm, rFa, o.level);
        f.visibleFalseAlarmRate = Bootstrap::interval(point.visibleFalseAlarm, rVisFa, o.level);
    } else {
        // A handful of cue-free moments cannot say how the listener moves at random: a
        // bootstrap over three values gives a narrow interval around noise.
        f.auc = f.falseAlarmRate = f.visibleFalseAlarmRate = Estimate{};
        std::fill(f.sampleAuc.begin(), f.sampleAuc.end(), kNaN);
    }
    f.latencyMedian = Bootstrap::interval(point.latency, rLat, o.level);
    f.visibleLatencyMedian = Bootstrap::interval(point.visibleLatency, rVisLat, o.level);
    f.sizeRelativeToGt = Bootstrap::interval(point.relative, rRel, o.level);
    return f;
}

}  // namespace

const char* cueResponseName(CueResponse response) {
    switch (response) {
        case CueResponse::Nod:
            return "nod";
        case CueResponse::MirrorSmile:
            return "mirror_smile";
        case CueResponse::BrowRaise:
            return "brow_raise";
    }
    return "?";
}

std::vector<CueResponse> cueResponses() {
    return {CueResponse::Nod, CueResponse::MirrorSmile, CueResponse::BrowRaise};
}

std::vector<std::string> cueTypes() {
    return {"pause_onset", "laugh", "emphasis"};
}

double visibleThreshold(CueResponse response) {
    switch (response) {
        case CueResponse::Nod:
            return 0.02;
        case CueResponse::MirrorSmile:
            return 0.3;
        case CueResponse::BrowRaise:
            return 0.25;
    }
    return 0.02;
}

bool plantedAs(const SynthEvent& event, CueResponse response) {
    switch (response) {
        case CueResponse::Nod:
            return event.response == "nod";
        case CueResponse::MirrorSmile:
            return event.response == "mirror_smile" || event.response == "smile";
        case CueResponse::BrowRaise:
            return event.response == "brow_raise";
    }
    return false;
}

std::vector<double> centredMovingAverage(const std::vector<double>& x, int frames) {
    const int half = oddWindow(frames) / 2;
    const int n = int(x.size());
    std::vector<double> out(x.size());
    // Summed afresh per frame (not from running prefix sums, whose rounding grows along the
    // sequence): a constant input gives the same value everywhere, so a held pose has size 0.
    for (int t = 0; t < n; ++t) {
        const int lo = std::max(0, t - half), hi = std::min(n - 1, t + half);
        double sum = 0;
        for (int k = lo; k <= hi; ++k)
            sum += x[size_t(k)];
        out[size_t(t)] = sum / double(hi - lo + 1);
    }
    return out;
}

std::vector<double> highPass(const std::vector<double>& x, int frames) {
    std::vector<double> out = centredMovingAverage(x, frames);
    for (size_t t = 0; t < x.size(); ++t)
        out[t] = x[t] - out[t];
    return out;
}

ResponseSignals responseSignals(const MotionSequence& listener, CueResponse response,
                                const CueResponseOptions& options) {
    ResponseSignals s;
    if (response == CueResponse::Nod) {
        const std::vector<double> pitch = nodSeries(listener);
        s.size = highPass(pitch, options.highPassFrames);
        s.onset = highPass(pitch, options.onsetHighPassFrames);
        return s;
    }
    const int column =
        response == CueResponse::MirrorSmile ? options.smileColumn : options.browColumn;
    s.size.resize(size_t(listener.frames()));
    for (int t = 0; t < listener.frames(); ++t)
        s.size[size_t(t)] = listener.data()(t, column);
    s.onset = s.size;
    return s;
}

double responseSize(const ResponseSignals& signals, CueResponse response, int frame,
                    const CueResponseOptions& options) {
    if (!windowFits(signals, frame, options))
        return kNaN;
    const std::vector<double>& x = signals.size;
    const int end = frame + options.windowFrames;
    if (response == CueResponse::Nod) {
        const int begin = frame + std::max(options.nodOffsetFrames, 0);
        if (begin >= end)
            return kNaN;
        const auto [lo, hi] = std::minmax_element(x.begin() + begin, x.begin() + end);
        return *hi - *lo;
    }
    return *std::max_element(x.begin() + frame, x.begin() + end) -
           preCueBaseline(x, frame, options);
}

int responseLatency(const ResponseSignals& signals, CueResponse response, int frame,
                    double threshold, const CueResponseOptions& options) {
    if (!windowFits(signals, frame, options))
        return -1;
    const double half = 0.5 * threshold;
    const std::vector<double>& x = signals.onset;
    const int end = frame + options.windowFrames;
    if (response == CueResponse::Nod) {
        for (int t = frame + std::max(options.nodOffsetFrames, 0); t < end; ++t)
            if (std::abs(x[size_t(t)]) > half)
                return t - frame;
        return -1;
    }
    const double baseline = preCueBaseline(x, frame, options);
    for (int t = frame; t < end; ++t)
        if (x[size_t(t)] - baseline > half)
            return t - frame;
    return -1;
}

std::vector<int> randomMoments(int frames, const std::vector<SynthEvent>& events,
                               const std::string& cueType, CueResponse response,
                               const CueResponseOptions& options, uint64_t seed) {
    const int lo = std::max(options.baselineFrames, 0), hi = frames - options.windowFrames;
    if (hi < lo || options.randomMoments <= 0)
        return {};
    const int sep = std::max(options.separationFrames, 0);
    std::vector<char> allowed(size_t(hi - lo + 1), 1);
    // Excludes the open interval (a, b) of frames.
    auto exclude = [&](long a, long b) {
        for (long m = std::max<long>(a + 1, lo); m < b && m <= hi; ++m)
            allowed[size_t(m - lo)] = 0;
    };
    for (const SynthEvent& e : events) {
        if (e.type == cueType)
            exclude(long(e.frame) - sep, long(e.frame) + sep);
        if (plantedAs(e, response) && e.responseFrame >= 0)
            exclude(long(e.responseFrame) - sep,
                    long(std::max(e.responseEndFrame, e.responseFrame)) + sep);
    }
    std::vector<int> candidates;
    for (int m = lo; m <= hi; ++m)
        if (allowed[size_t(m - lo)])
            candidates.push_back(m);
    const size_t count = size_t(options.randomMoments);
    if (candidates.size() > count) {
        Rng rng(seed);
        for (size_t i = 0; i < count; ++i)
            std::swap(
                candidates[i],
                candidates[size_t(rng.uniformInt(int64_t(i), int64_t(candidates.size()) - 1))]);
        candidates.resize(count);
        std::sort(candidates.begin(), candidates.end());
    }
    return candidates;
}

double mannWhitneyAuc(const std::vector<double>& positives, const std::vector<double>& negatives) {
    return mannWhitneyAuc(positives, std::vector<double>(positives.size(), 1.0), negatives,
                          std::vector<double>(negatives.size(), 1.0));
}

double mannWhitneyAuc(const std::vector<double>& positives,
                      const std::vector<double>& positiveWeights,
                      const std::vector<double>& negatives,
                      const std::vector<double>& negativeWeights) {
    Pool pos, neg;
    for (size_t k = 0; k < std::min(positives.size(), positiveWeights.size()); ++k)
        pos.add(positives[k], int(k));
    for (size_t k = 0; k < std::min(negatives.size(), negativeWeights.size()); ++k)
        neg.add(negatives[k], int(k));
    neg.sortByValue();
    return pooledAuc(pos, positiveWeights, neg, negativeWeights);
}

double weightedQuantile(const std::vector<double>& values, const std::vector<double>& weights,
                        double q) {
    std::vector<std::pair<double, double>> vw;
    for (size_t k = 0; k < std::min(values.size(), weights.size()); ++k)
        if (std::isfinite(values[k]) && weights[k] > 0)
            vw.emplace_back(values[k], std::round(weights[k]));
    std::sort(vw.begin(), vw.end());
    double total = 0;
    for (const auto& p : vw)
        total += p.second;
    if (total <= 0)
        return kNaN;
    const double pos = std::clamp(q, 0.0, 1.0) * (total - 1);
    const double lowRank = std::floor(pos);
    // The value of the expanded sample at 0-based rank r.
    auto at = [&](double r) {
        double seen = 0;
        for (const auto& p : vw) {
            seen += p.second;
            if (r < seen)
                return p.first;
        }
        return vw.back().first;
    };
    const double a = at(lowRank), b = at(std::min(lowRank + 1, total - 1));
    return a + (pos - lowRank) * (b - a);
}

namespace {

double stdDev(const std::vector<double>& x) {
    if (x.empty())
        return 0;
    double mean = 0, sq = 0;
    for (double v : x)
        mean += v;
    mean /= double(x.size());
    for (double v : x)
        sq += (v - mean) * (v - mean);
    return std::sqrt(sq / double(x.size()));
}

// Accumulates PostureFigures over a method's conversations and samples.
struct PostureTally {
    std::array<double, 3> spread{}, posture{}, motion{}, lean{};
    int takes = 0;

    // `gt`: the conversation's own listener, the lean's reference (same frame count).
    void add(const MotionSequence& m, const MotionSequence& gt, int postureFrames) {
        for (size_t a = 0; a < 3; ++a) {
            std::vector<double> x(size_t(m.frames()));
            double offset = 0;
            for (int t = 0; t < m.frames(); ++t) {
                x[size_t(t)] = double(m.data()(t, kRotationOffset + int(a)));
                offset += x[size_t(t)] - double(gt.data()(t, kRotationOffset + int(a)));
            }
            lean[a] += m.frames() > 0 ? offset / m.frames() : 0.0;
            const std::vector<double> slow = centredMovingAverage(x, postureFrames);
            std::vector<double> rest(x.size());
            for (size_t t = 0; t < x.size(); ++t)
                rest[t] = x[t] - slow[t];
            spread[a] += stdDev(x);
            posture[a] += stdDev(slow);
            motion[a] += stdDev(rest);
        }
        ++takes;
    }

    PostureFigures figures(const std::string& method, const PostureFigures* gt) const {
        PostureFigures f;
        f.method = method;
        const double n = std::max(1, takes);
        auto relative = [](double v, double g) { return g > 0 ? v / g : kNaN; };
        for (size_t a = 0; a < 3; ++a) {
            f.spread[a] = spread[a] / n;
            f.postureSpread[a] = posture[a] / n;
            f.motionSpread[a] = motion[a] / n;
            f.lean[a] = lean[a] / n;
            const PostureFigures& g = gt ? *gt : f;
            f.spreadRelativeToGt[a] = relative(f.spread[a], g.spread[a]);
            f.postureSpreadRelativeToGt[a] = relative(f.postureSpread[a], g.postureSpread[a]);
            f.motionSpreadRelativeToGt[a] = relative(f.motionSpread[a], g.motionSpread[a]);
        }
        return f;
    }
};

}  // namespace

Result<CueReport> evaluateCueResponses(const std::vector<CueConversation>& conversations,
                                       const std::vector<CueMethod>& methods,
                                       const CueResponseOptions& options, Progress& progress) {
    if (conversations.empty())
        return makeError(ErrorCode::InvalidArgument, "cue evaluation: no conversation to score");
    const CueResponseOptions& o = options;
    const std::vector<std::string> cues = cueTypes();
    const std::vector<CueResponse> responses = cueResponses();
    const int nConv = int(conversations.size());
    const int nCue = int(cues.size()), nResp = int(responses.size());

    CueReport report;
    report.options = o;
    for (const CueConversation& c : conversations)
        report.conversations.push_back(c.id);

    // Random moments per conversation and (cue type, response): the same for every method.
    std::vector<std::vector<std::vector<int>>> moments(static_cast<size_t>(nConv));
    for (int c = 0; c < nConv; ++c)
        for (int ci = 0; ci < nCue; ++ci)
            for (int ri = 0; ri < nResp; ++ri)
                moments[size_t(c)].push_back(randomMoments(
                    conversations[size_t(c)].frames(), conversations[size_t(c)].events,
                    cues[size_t(ci)], responses[size_t(ri)], o,
                    mixSeed(mixSeed(o.seed, 0x6d6f6d656e74ull + uint64_t(c)),
                            uint64_t(ci * nResp + ri))));

    // The rows: per cue type and response, all cues, then (when the log has any) the cues the
    // planted listener answered with that response.
    std::vector<RowPlan> plans;
    for (int ci = 0; ci < nCue; ++ci) {
        for (int ri = 0; ri < nResp; ++ri) {
            for (const bool answered : {false, true}) {
                RowPlan p;
                p.cueType = ci;
                p.response = ri;
                p.row.cue = cues[size_t(ci)];
                p.row.response = responses[size_t(ri)];
                p.row.answeredOnly = answered;
                std::vector<double> lags;
                int present = 0;
                for (int c = 0; c < nConv; ++c) {
                    const CueConversation& conv = conversations[size_t(c)];
                    for (const SynthEvent& e : conv.events) {
                        if (e.type != p.row.cue || (answered && !plantedAs(e, p.row.response)))
                            continue;
                        ++present;
                        if (e.frame < 0 || e.frame + o.windowFrames > conv.frames()) {
                            ++p.row.skippedCues;
                            continue;
                        }
                        p.cueConv.push_back(c);
                        p.cueFrame.push_back(e.frame);
                        if (plantedAs(e, p.row.response) && e.lagFrames >= 0)
                            lags.push_back(e.lagFrames);
                    }
                    const int early = int(std::lround(2 * conv.listener.fps()));
                    for (int m : moments[size_t(c)][size_t(ci * nResp + ri)]) {
                        p.momentConv.push_back(c);
                        p.momentFrame.push_back(m);
                        if (m < early)
                            ++p.row.earlyMoments;
                    }
                }
                if (present == 0)
                    continue;
                p.row.plantedLagMedian =
                    weightedQuantile(lags, std::vector<double>(lags.size(), 1.0), 0.5);
                plans.push_back(std::move(p));
            }
        }
    }

    // Thresholds from the GT: pooled over conversations and the cue types' random moments.
    report.thresholds.assign(size_t(nResp), kNaN);
    for (int ri = 0; ri < nResp; ++ri) {
        std::vector<double> sizes;
        for (int c = 0; c < nConv; ++c) {
            const ResponseSignals sig =
                responseSignals(conversations[size_t(c)].listener, responses[size_t(ri)], o);
            std::vector<int> frames;
            for (int ci = 0; ci < nCue; ++ci) {
                const auto& m = moments[size_t(c)][size_t(ci * nResp + ri)];
                frames.insert(frames.end(), m.begin(), m.end());
            }
            std::sort(frames.begin(), frames.end());
            frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
            for (int f : frames)
                sizes.push_back(responseSize(sig, responses[size_t(ri)], f, o));
        }
        const double thr = weightedQuantile(sizes, std::vector<double>(sizes.size(), 1.0),
                                            o.thresholdPercentile / 100.0);
        report.thresholds[size_t(ri)] = std::isfinite(thr) ? thr : 0.0;
    }
    for (RowPlan& p : plans)
        p.row.threshold = report.thresholds[size_t(p.response)];

    // GT first, then the methods.
    std::vector<CueMethod> all;
    all.push_back({"GT", 1, [&conversations](int c, int) -> Result<MotionSequence> {
                       return conversations[size_t(c)].listener;
                   }});
    all.insert(all.end(), methods.begin(), methods.end());
    int64_t total = 0, done = 0;
    for (const CueMethod& m : all)
        total += int64_t(std::max(m.samples, 1)) * nConv;

    std::vector<RowObservations> gtObs;
    for (const CueMethod& method : all) {
        PostureTally posture;
        const int samples = std::max(method.samples, 1);
        report.methods.push_back(method.name);
        report.methodSamples.push_back(samples);
        std::vector<RowObservations> obs(plans.size());
        for (size_t r = 0; r < plans.size(); ++r) {
            obs[r].size.assign(size_t(samples),
                               std::vector<double>(plans[r].cueFrame.size(), kNaN));
            obs[r].latency = obs[r].visibleLatency = obs[r].size;
            obs[r].random.assign(size_t(samples),
                                 std::vector<double>(plans[r].momentFrame.size(), kNaN));
        }
        for (int c = 0; c < nConv; ++c) {
            const CueConversation& conv = conversations[size_t(c)];
            for (int s = 0; s < samples; ++s) {
                progress.update(done++, total, "cues: " + method.name + " on " + conv.id);
                if (progress.isCancelled())
                    return makeError(ErrorCode::Cancelled, "cue evaluation cancelled");
                auto motion = method.listener(c, s);
                if (!motion.ok())
                    return motion.error().withContext(method.name + " on " + conv.id);
                if (motion->frames() != conv.frames())
                    return makeError(ErrorCode::Mismatch,
                                     method.name + " on " + conv.id + ": listener motion has " +
                                         std::to_string(motion->frames()) + " frames, expected " +
                                         std::to_string(conv.frames()));
                LS_TRY(motion->checkFinite(method.name + " on " + conv.id));
                posture.add(*motion, conv.listener, o.postureFrames);
                for (int ri = 0; ri < nResp; ++ri) {
                    const CueResponse resp = responses[size_t(ri)];
                    const ResponseSignals sig = responseSignals(*motion, resp, o);
                    const double thr = report.thresholds[size_t(ri)];
                    const double visible = visibleThreshold(resp);
                    for (size_t r = 0; r < plans.size(); ++r) {
                        const RowPlan& p = plans[r];
                        if (p.response != ri)
                            continue;
                        for (size_t k = 0; k < p.cueFrame.size(); ++k) {
                            if (p.cueConv[k] != c)
                                continue;
                            const double size = responseSize(sig, resp, p.cueFrame[k], o);
                            obs[r].size[size_t(s)][k] = size;
                            if (size > thr) {
                                const int lat = responseLatency(sig, resp, p.cueFrame[k], thr, o);
                                obs[r].latency[size_t(s)][k] = lat >= 0 ? double(lat) : kNaN;
                            }
                            if (size > visible) {
                                const int lat =
                                    responseLatency(sig, resp, p.cueFrame[k], visible, o);
                                obs[r].visibleLatency[size_t(s)][k] = lat >= 0 ? double(lat) : kNaN;
                            }
                        }
                        for (size_t k = 0; k < p.momentFrame.size(); ++k)
                            if (p.momentConv[k] == c)
                                obs[r].random[size_t(s)][k] =
                                    responseSize(sig, resp, p.momentFrame[k], o);
                    }
                }
            }
        }
        if (gtObs.empty())
            gtObs = obs;
        report.posture.push_back(
            posture.figures(method.name, report.posture.empty() ? nullptr : &report.posture[0]));
        for (size_t r = 0; r < plans.size(); ++r) {
            const RowPlan& p = plans[r];
            const uint64_t rowSeed = mixSeed(o.seed, 0x63756573ull + r);
            CueMethodResult result;
            result.method = method.name;
            std::vector<int> cueIdx(p.cueFrame.size()), momIdx(p.momentFrame.size());
            std::iota(cueIdx.begin(), cueIdx.end(), 0);
            std::iota(momIdx.begin(), momIdx.end(), 0);
            const double visible = visibleThreshold(p.row.response);
            result.overall =
                figuresFor(obs[r], gtObs[r], p.row.threshold, visible, cueIdx, momIdx, o, rowSeed);
            for (int c = 0; c < nConv; ++c) {
                std::vector<int> ci, mi;
                for (size_t k = 0; k < p.cueConv.size(); ++k)
                    if (p.cueConv[k] == c)
                        ci.push_back(int(k));
                for (size_t k = 0; k < p.momentConv.size(); ++k)
                    if (p.momentConv[k] == c)
                        mi.push_back(int(k));
                result.perConversation.push_back(figuresFor(obs[r], gtObs[r], p.row.threshold,
                                                            visible, ci, mi, o,
                                                            mixSeed(rowSeed, uint64_t(c) + 1)));
            }
            plans[r].row.methods.push_back(std::move(result));
        }
    }
    progress.update(total, total, "cues: done");
    for (RowPlan& p : plans)
        report.rows.push_back(std::move(p.row));
    return report;
}

const CueRow* findCueRow(const CueReport& report, const std::string& cue, CueResponse response,
                         bool answeredOnly) {
    for (const CueRow& r : report.rows)
        if (r.cue == cue && r.response == response && r.answeredOnly == answeredOnly)
            return &r;
    return nullptr;
}

const CueFigures* findCueFigures(const CueRow& row, const std::string& method) {
    for (const CueMethodResult& m : row.methods)
        if (m.method == method)
            return &m.overall;
    return nullptr;
}

}  // namespace ls
