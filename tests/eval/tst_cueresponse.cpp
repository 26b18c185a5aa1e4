// The event-locked (per cue) evaluation: measures on planted fixtures built in code, and a
// conversation folder of a tiny synthetic corpus end to end.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/base/json.h"
#include "core/base/rng.h"
#include "core/eval/cueconversation.h"
#include "core/eval/cuemarks.h"
#include "core/eval/cuemethods.h"
#include "core/eval/cuereport.h"
#include "core/eval/cueresponse.h"
#include "core/synth/corpus.h"
#include "core/synth/synthconfig.h"
#include "tests/testutil.h"

namespace ls {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kLag = 17;
constexpr int kFrames = 7200;

// Per-frame head pitch and smile of a listener; everything else at rest.
struct Signals {
    std::vector<double> pitch, smile;
};

// Slow sway (periods 6 s and 2.7 s) plus a little noise; the smile rests at 0.05 with slow noise.
Signals idleListener(uint64_t seed) {
    Rng rng(seed);
    Signals s;
    double slow = 0;
    for (int t = 0; t < kFrames; ++t) {
        const double sec = t / 30.0;
        s.pitch.push_back(0.03 * std::sin(2 * kPi * sec / 6.0) +
                          0.01 * std::sin(2 * kPi * sec / 2.7 + 1.0) + 0.0005 * rng.normal());
        slow = 0.95 * slow + 0.005 * rng.normal();
        s.smile.push_back(0.05 + slow);
    }
    return s;
}

// A planted nod: `cycles` sin^2 cycles at 2.5 Hz of 0.08 rad from `start`.
void addNod(Signals& s, int start, int cycles = 2) {
    const double f = 2.5, amplitude = 0.08;
    const int length = int(std::lround(cycles / f * 30.0));
    for (int k = 0; k < length && start + k < kFrames; ++k) {
        const double tau = k / 30.0;
        const int cycle = int(tau * f);
        const double v = std::sin(kPi * f * tau);
        s.pitch[size_t(start + k)] += amplitude * (1.0 - 0.25 * cycle) * v * v;
    }
}

double smoothstep(double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3 - 2 * x);
}

// A mirror smile: 0.3 s attack, 1 s hold, 0.8 s release, peak 1.2.
void addSmile(Signals& s, int start) {
    for (int k = 0; k < 90 && start + k < kFrames; ++k) {
        const double w = k < 9    ? smoothstep(k / 9.0)
                         : k < 39 ? 1.0
                                  : 1.0 - smoothstep((k - 39) / 24.0);
        s.smile[size_t(start + k)] += 1.2 * w;
    }
}

MotionSequence toMotion(const Signals& s) {
    MotionSequence m(kFrames);
    m.data().setZero();
    for (int t = 0; t < kFrames; ++t) {
        EulerAngles e;
        e.pitch = s.pitch[size_t(t)];
        m.data().block<1, 3>(t, kRotationOffset) = eulerToAxisAngle(e).transpose();
        m.data()(t, kSynthSmile) = float(s.smile[size_t(t)]);
    }
    return m;
}

// Cues about every 280 frames (jittered), each answered with `response` kLag frames later.
std::vector<SynthEvent> plantedCues(const std::string& type, const std::string& response,
                                    uint64_t seed) {
    Rng rng(seed);
    std::vector<SynthEvent> events;
    for (int f = 100; f + 120 < kFrames; f += 280) {
        SynthEvent e;
        e.type = type;
        e.frame = f + int(rng.uniformInt(0, 40));
        e.endFrame = e.frame + 20;
        e.response = response;
        e.lagFrames = kLag;
        e.responseFrame = e.frame + kLag;
        e.responseEndFrame = e.responseFrame + (response == "nod" ? 24 : 90);
        events.push_back(e);
    }
    return events;
}

CueConversation conversationOf(std::vector<SynthEvent> events, const Signals& listener) {
    CueConversation c;
    c.id = "fixture";
    c.events = std::move(events);
    c.listener = toMotion(listener);
    return c;
}

CueResponseOptions quickOptions() {
    CueResponseOptions o;
    o.bootstrap = 50;
    return o;
}

const CueFigures& figures(const CueReport& r, const std::string& cue, CueResponse response,
                          const std::string& method, bool answered = false) {
    const CueRow* row = findCueRow(r, cue, response, answered);
    EXPECT_NE(row, nullptr) << cue << " x " << cueResponseName(response);
    static const CueFigures none;
    if (!row)
        return none;
    const CueFigures* f = findCueFigures(*row, method);
    EXPECT_NE(f, nullptr) << method;
    return f ? *f : none;
}

CueMethod fixedMethod(const std::string& name, std::vector<MotionSequence> perSample) {
    CueMethod m;
    m.name = name;
    m.samples = int(perSample.size());
    m.listener = [perSample](int, int s) -> Result<MotionSequence> { return perSample[size_t(s)]; };
    return m;
}

TEST(CueResponse, MannWhitneyAucCountsTiesHalfAndWeightsAsMultiplicities) {
    EXPECT_DOUBLE_EQ(mannWhitneyAuc({1, 2, 3}, {0}), 1.0);
    EXPECT_DOUBLE_EQ(mannWhitneyAuc({0}, {1, 2}), 0.0);
    EXPECT_DOUBLE_EQ(mannWhitneyAuc({1, 1}, {1}), 0.5);
    EXPECT_DOUBLE_EQ(mannWhitneyAuc({1, 3}, {2}), 0.5);
    EXPECT_TRUE(std::isnan(mannWhitneyAuc({}, {1})));
    EXPECT_DOUBLE_EQ(mannWhitneyAuc({1, 3}, {1, 2}, {2, 0}, {1, 0}),
                     mannWhitneyAuc({1, 3, 3}, {2}));
    EXPECT_DOUBLE_EQ(weightedQuantile({1, 2, 3, 4}, {1, 1, 1, 1}, 0.5), 2.5);
    EXPECT_DOUBLE_EQ(weightedQuantile({1, 2, 3, 4}, {1, 1, 1, 1}, 0.95), 3.85);  // numpy
    EXPECT_DOUBLE_EQ(weightedQuantile({1, 5}, {2, 1}, 0.5), 1.0);                // {1, 1, 5}
}

TEST(CueResponse, HighPassRemovesSlowSwayButKeepsNods) {
    Signals idle = idleListener(3);
    CueResponseOptions o;
    const ResponseSignals quiet = responseSignals(toMotion(idle), CueResponse::Nod, o);
    addNod(idle, 1000);
    const ResponseSignals nod = responseSignals(toMotion(idle), CueResponse::Nod, o);
    EXPECT_LT(responseSize(quiet, CueResponse::Nod, 983, o), 0.01);
    EXPECT_GT(responseSize(nod, CueResponse::Nod, 983, o), 0.06);
    EXPECT_TRUE(std::isnan(responseSize(nod, CueResponse::Nod, kFrames - 10, o)));
    EXPECT_EQ(centredMovingAverage({1, 2, 3, 4}, 3), (std::vector<double>{1.5, 2, 3, 3.5}));
}

// The latency is the first frame past half the GT's threshold, so a listener that twitches a
// little (under the visible size) just after each cue and nods on time reports the twitch; the
// visible latency (over visible hits, at half the visible threshold) reports the nod.
TEST(CueResponse, VisibleLatencyTimesTheNodNotTheTwitchBeforeIt) {
    const std::vector<SynthEvent> events = plantedCues("pause_onset", "nod", 2);
    Signals gt = idleListener(5), twitchy = idleListener(5);
    for (const SynthEvent& e : events) {
        addNod(gt, e.responseFrame);
        addNod(twitchy, e.responseFrame);
        for (int k = 0; k < 4; ++k)  // +-0.006 rad: a third of a degree
            twitchy.pitch[size_t(e.frame + 4 + k)] += k % 2 ? -0.006 : 0.006;
    }
    const std::vector<CueConversation> convs = {conversationOf(events, gt)};
    auto report =
        evaluateCueResponses(convs, {fixedMethod("Twitchy", {toMotion(twitchy)})}, quickOptions());
    ASSERT_TRUE(report.ok()) << report.error().message;
    const CueFigures& g = figures(*report, "pause_onset", CueResponse::Nod, "GT");
    const CueFigures& t = figures(*report, "pause_onset", CueResponse::Nod, "Twitchy");
    EXPECT_NEAR(g.latencyMedian.value, kLag, 2.0);
    EXPECT_NEAR(g.visibleLatencyMedian.value, kLag, 2.0);
    EXPECT_LE(g.visibleLatencyQ1, g.visibleLatencyMedian.value);
    EXPECT_GE(g.visibleLatencyQ3, g.visibleLatencyMedian.value);
    EXPECT_LT(t.latencyMedian.value, 8.0) << "the twitch, 4 frames after the cue";
    EXPECT_NEAR(t.visibleLatencyMedian.value, g.visibleLatencyMedian.value, 1.0);
    EXPECT_LE(t.visibleLatencyMedian.low, t.visibleLatencyMedian.value);
    EXPECT_NEAR(t.visibleLatencyMedian.low, t.visibleLatencyMedian.value, 2.0)
        << "the interval is the visible latency's, not the twitch's";
    EXPECT_NEAR(t.visibleLatencyMedian.high, t.visibleLatencyMedian.value, 2.0);
    // A listener that never moves visibly has no visible latency.
    const CueFigures& still = figures(*report, "pause_onset", CueResponse::MirrorSmile, "Twitchy");
    EXPECT_TRUE(std::isnan(still.visibleLatencyMedian.value));
    const std::string md = cueReportMarkdown(*report, "twitch");
    const size_t header = md.find("| method | n cues |");
    ASSERT_NE(header, std::string::npos);
    EXPECT_NE(md.find("visible latency [IQR]", header), std::string::npos);
    // Every line of the first table has as many cells as its header.
    auto cells = [&](size_t at) {
        const std::string line = md.substr(at, md.find('\n', at) - at);
        return std::count(line.begin(), line.end(), '|');
    };
    const size_t firstRow = md.find("| GT |", header);
    ASSERT_NE(firstRow, std::string::npos);
    EXPECT_EQ(cells(firstRow), cells(header));
    EXPECT_EQ(cells(md.find("| Twitchy |", header)), cells(header));
    const Json j = cueReportJson(*report);
    EXPECT_TRUE(j.dump().find("visible_latency_median") != std::string::npos);
}

TEST(CueResponse, RandomMomentsKeepAwayFromCuesAndPlantedResponses) {
    const std::vector<SynthEvent> events = plantedCues("pause_onset", "nod", 1);
    CueResponseOptions o;
    const std::vector<int> m =
        randomMoments(kFrames, events, "pause_onset", CueResponse::Nod, o, 9);
    ASSERT_FALSE(m.empty());
    EXPECT_LE(int(m.size()), o.randomMoments);
    EXPECT_TRUE(std::is_sorted(m.begin(), m.end()));
    for (int f : m) {
        EXPECT_GE(f, o.baselineFrames);
        EXPECT_LE(f + o.windowFrames, kFrames);
        for (const SynthEvent& e : events) {
            EXPECT_GE(std::abs(f - e.frame), o.separationFrames);
            EXPECT_TRUE(f <= e.responseFrame - o.separationFrames ||
                        f >= e.responseEndFrame + o.separationFrames);
        }
    }
    EXPECT_EQ(m, randomMoments(kFrames, events, "pause_onset", CueResponse::Nod, o, 9));
    EXPECT_NE(m, randomMoments(kFrames, events, "pause_onset", CueResponse::Nod, o, 10));
    // Another response type ignores the planted nods; a short sequence has fewer moments.
    EXPECT_EQ(randomMoments(kFrames, events, "laugh", CueResponse::BrowRaise, o, 9).size(), 200u);
    EXPECT_EQ(randomMoments(100, {}, "laugh", CueResponse::Nod, o, 9).size(), 31u);
}

TEST(CueResponse, PlantedNodsAfterPauseOnsetsAreFoundWithTheirLag) {
    const std::vector<SynthEvent> events = plantedCues("pause_onset", "nod", 2);
    Signals gt = idleListener(5);
    for (const SynthEvent& e : events)
        addNod(gt, e.responseFrame, 1 + e.frame % 3);
    const std::vector<CueConversation> convs = {conversationOf(events, gt)};

    // Nods at random times (four draws), and a listener that never moves.
    std::vector<MotionSequence> randomNods;
    for (uint64_t s = 0; s < 4; ++s) {
        Signals l = idleListener(100 + s);
        Rng rng(200 + s);
        for (size_t i = 0; i < events.size(); ++i)
            addNod(l, int(rng.uniformInt(0, kFrames - 40)), 2);
        randomNods.push_back(toMotion(l));
    }
    // A held pose (as the Median baseline): not zero, so rounding in the filters would show.
    const MotionSequence still =
        toMotion(Signals{std::vector<double>(kFrames, 0.1234), std::vector<double>(kFrames, 0.37)});
    const std::vector<CueMethod> methods = {fixedMethod("RandomNods", randomNods),
                                            fixedMethod("Still", {still})};
    auto report = evaluateCueResponses(convs, methods, quickOptions());
    ASSERT_TRUE(report.ok()) << report.error().message;

    const CueFigures& g = figures(*report, "pause_onset", CueResponse::Nod, "GT");
    EXPECT_EQ(g.cues, int(events.size()));
    EXPECT_GT(g.randomMoments, 50);
    EXPECT_GT(g.auc.value, 0.95);
    EXPECT_LE(g.auc.low, g.auc.value);
    EXPECT_GE(g.auc.high, g.auc.value);
    EXPECT_GT(g.hitRate.value, 0.9);
    EXPECT_LT(g.falseAlarmRate.value, 0.15);
    EXPECT_NEAR(g.latencyMedian.value, kLag, 2.0);
    EXPECT_NEAR(g.sizeRelativeToGt.value, 1.0, 1e-12);
    const CueRow* row = findCueRow(*report, "pause_onset", CueResponse::Nod, false);
    ASSERT_NE(row, nullptr);
    EXPECT_DOUBLE_EQ(row->plantedLagMedian, kLag);
    EXPECT_GT(row->threshold, 0.0);
    ASSERT_NE(findCueRow(*report, "pause_onset", CueResponse::Nod, true), nullptr);
    EXPECT_EQ(findCueRow(*report, "laugh", CueResponse::Nod, false), nullptr);  // no laughs

    const CueFigures& r = figures(*report, "pause_onset", CueResponse::Nod, "RandomNods");
    EXPECT_EQ(r.samples, 4);
    EXPECT_EQ(r.sampleAuc.size(), 4u);
    EXPECT_NEAR(r.auc.value, 0.5, 0.15);
    EXPECT_LT(r.hitRate.value, 0.6);

    const CueFigures& s = figures(*report, "pause_onset", CueResponse::Nod, "Still");
    EXPECT_EQ(s.hitRate.value, 0.0);
    EXPECT_EQ(s.falseAlarmRate.value, 0.0);
    EXPECT_DOUBLE_EQ(s.auc.value, 0.5);
    EXPECT_TRUE(std::isnan(s.latencyMedian.value));
    EXPECT_NEAR(s.sizeRelativeToGt.value, 0.0, 1e-9);
    EXPECT_DOUBLE_EQ(figures(*report, "pause_onset", CueResponse::MirrorSmile, "Still").auc.value,
                     0.5);

    // The per-conversation figures of a single conversation are the overall ones.
    EXPECT_DOUBLE_EQ(row->methods[0].perConversation.at(0).auc.value, g.auc.value);

    // At the visible threshold (0.02 rad): GT's nods are seen, the random nods are seen at
    // random moments too, the still listener never.
    EXPECT_GT(g.visibleHitRate.value, 0.9);
    EXPECT_LT(g.visibleFalseAlarmRate.value, 0.05);
    EXPECT_GT(r.visibleFalseAlarmRate.value, 0.1);
    EXPECT_EQ(s.visibleHitRate.value, 0.0);
    EXPECT_EQ(s.visibleFalseAlarmRate.value, 0.0);
}

TEST(CueResponse, RandomMomentsAtAConversationsStartAreCounted) {
    // Pauses every 100 frames from frame 100 to the end, each answered: the only cue-free time is
    // before the first cue, so every random moment lies in the first 2 s (where a take starts
    // from nothing). With cues every ~280 frames, few of them do.
    std::vector<SynthEvent> dense;
    for (int f = 100; f + 100 <= kFrames; f += 100) {
        SynthEvent e;
        e.type = "pause_onset";
        e.frame = f;
        e.endFrame = f + 20;
        e.response = "nod";
        e.lagFrames = kLag;
        e.responseFrame = f + kLag;
        e.responseEndFrame = e.responseFrame + 24;
        dense.push_back(e);
    }
    for (const bool isDense : {true, false}) {
        const std::vector<SynthEvent> events =
            isDense ? dense : plantedCues("pause_onset", "nod", 2);
        auto report =
            evaluateCueResponses({conversationOf(events, idleListener(5))}, {}, quickOptions());
        ASSERT_TRUE(report.ok()) << report.error().message;
        const CueRow* row = findCueRow(*report, "pause_onset", CueResponse::Nod, false);
        ASSERT_NE(row, nullptr);
        const CueFigures& g = figures(*report, "pause_onset", CueResponse::Nod, "GT");
        ASSERT_GT(g.randomMoments, 0);
        if (isDense)
            EXPECT_EQ(row->earlyMoments, g.randomMoments);
        else
            EXPECT_LT(row->earlyMoments, g.randomMoments / 4);
    }
}

TEST(CueResponse, VariantsAreSummarisedAsTheMeanAndRangeOfTheirBundles) {
    const std::vector<SynthEvent> events = plantedCues("pause_onset", "nod", 2);
    Signals gt = idleListener(5);
    for (const SynthEvent& e : events)
        addNod(gt, e.responseFrame, 1 + e.frame % 3);
    Signals late = idleListener(6);  // answers every cue, 10 frames late
    for (const SynthEvent& e : events)
        addNod(late, e.responseFrame + 10, 2);
    const MotionSequence still =
        toMotion(Signals{std::vector<double>(kFrames, 0.1234), std::vector<double>(kFrames, 0.37)});
    auto report = evaluateCueResponses(
        {conversationOf(events, gt)},
        {fixedMethod("late", {toMotion(late)}), fixedMethod("still", {still})}, quickOptions());
    ASSERT_TRUE(report.ok()) << report.error().message;
    report->variants = {{"a", {"late", "still"}}, {"Full", {"late"}}};
    const CueFigures& l = figures(*report, "pause_onset", CueResponse::Nod, "late");
    const CueFigures& s = figures(*report, "pause_onset", CueResponse::Nod, "still");
    ASSERT_GT(l.auc.value, s.auc.value);

    const Json json = cueReportJson(*report);
    EXPECT_EQ(json["variants"][0]["methods"][1], "still");
    const Json& row = json["rows"][0];
    ASSERT_EQ(row["cue"], "pause_onset");
    ASSERT_EQ(row["response"], "nod");
    const Json& a = row["variants"][0];
    EXPECT_EQ(a["label"], "a");
    EXPECT_EQ(a["bundles"], 2);
    EXPECT_DOUBLE_EQ(a["auc"]["mean"].get<double>(), (l.auc.value + s.auc.value) / 2);
    EXPECT_DOUBLE_EQ(a["auc"]["lowest"].get<double>(), s.auc.value);
    EXPECT_DOUBLE_EQ(a["auc"]["highest"].get<double>(), l.auc.value);
    // The still listener has no hits, so no latency: the mean is the late one's alone.
    EXPECT_DOUBLE_EQ(a["latency_median"]["mean"].get<double>(), l.latencyMedian.value);
    EXPECT_DOUBLE_EQ(a["visible_latency_median"]["mean"].get<double>(),
                     l.visibleLatencyMedian.value);
    EXPECT_DOUBLE_EQ(row["variants"][1]["auc"]["mean"].get<double>(), l.auc.value);

    const std::string md = cueReportMarkdown(*report, "t");
    const size_t section = md.find("## Table 2 per cue: the variants");
    ASSERT_NE(section, std::string::npos) << md;
    EXPECT_NE(md.find("a: late still; Full: late.", section), std::string::npos) << md;
    char cell[96];
    std::snprintf(cell, sizeof cell, "| a | 2 | %.2f [%.2f, %.2f] |",
                  (l.auc.value + s.auc.value) / 2, s.auc.value, l.auc.value);
    EXPECT_NE(md.find(cell, section), std::string::npos) << md.substr(section);
}

TEST(CueResponse, AnInvisibleTremorIsAFalseAlarmOnlyAtTheGroundTruthsThreshold) {
    const std::vector<SynthEvent> events = plantedCues("pause_onset", "nod", 2);
    Signals gt = idleListener(5);
    for (const SynthEvent& e : events)
        addNod(gt, e.responseFrame, 2);
    // The same nods plus a 2.5 Hz tremor of 0.004 rad: far above GT's idle noise, far below
    // what an animator sees.
    Signals tremor = gt;
    for (int t = 0; t < kFrames; ++t)
        tremor.pitch[size_t(t)] += 0.004 * std::sin(2 * kPi * 2.5 * t / 30.0);
    auto report = evaluateCueResponses({conversationOf(events, gt)},
                                       {fixedMethod("Tremor", {toMotion(tremor)})}, quickOptions());
    ASSERT_TRUE(report.ok()) << report.error().message;
    const CueFigures& f = figures(*report, "pause_onset", CueResponse::Nod, "Tremor");
    EXPECT_GT(f.falseAlarmRate.value, 0.9);
    EXPECT_LT(f.visibleFalseAlarmRate.value, 0.05);
    EXPECT_GT(f.visibleHitRate.value, 0.9);
    EXPECT_DOUBLE_EQ(visibleThreshold(CueResponse::Nod), CueJudgeOptions().nodThreshold);

    // Too few cue-free moments for a conversation: no AUC or false alarms, hits still counted.
    CueResponseOptions strict = quickOptions();
    strict.minRandomMoments = f.randomMoments + 1;
    auto few = evaluateCueResponses({conversationOf(events, gt)},
                                    {fixedMethod("Tremor", {toMotion(tremor)})}, strict);
    ASSERT_TRUE(few.ok()) << few.error().message;
    const CueFigures& n = figures(*few, "pause_onset", CueResponse::Nod, "Tremor");
    EXPECT_TRUE(std::isnan(n.auc.value));
    EXPECT_TRUE(std::isnan(n.falseAlarmRate.value));
    EXPECT_TRUE(std::isnan(n.sampleAuc.at(0)));
    EXPECT_DOUBLE_EQ(n.hitRate.value, f.hitRate.value);
}

TEST(CueResponse, HeadPostureSplitsTheSpreadIntoPostureAndMotion) {
    const std::vector<SynthEvent> events = plantedCues("pause_onset", "nod", 3);
    Signals gt = idleListener(6);
    for (const SynthEvent& e : events)
        addNod(gt, e.responseFrame, 2);
    // A head that wanders (an extra 0.05 rad sway with a 9 s period: posture) and one that
    // trembles (0.015 rad at 2.5 Hz: motion about the posture).
    // And one that holds its head pitched 0.04 rad above the GT's throughout (a lean).
    Signals wander = gt, tremor = gt, lean = gt;
    for (int t = 0; t < kFrames; ++t) {
        wander.pitch[size_t(t)] += 0.05 * std::sin(2 * kPi * t / (9.0 * 30.0));
        tremor.pitch[size_t(t)] += 0.015 * std::sin(2 * kPi * 2.5 * t / 30.0);
        lean.pitch[size_t(t)] += 0.04;
    }
    auto report = evaluateCueResponses(
        {conversationOf(events, gt)},
        {fixedMethod("Wander", {toMotion(wander)}), fixedMethod("Tremor", {toMotion(tremor)}),
         fixedMethod("Lean", {toMotion(lean)})},
        quickOptions());
    ASSERT_TRUE(report.ok()) << report.error().message;
    ASSERT_EQ(report->posture.size(), 4u);
    // The lean: the held offset, in pitch only; none for the GT or the trembling head.
    const PostureFigures& l = report->posture[3];
    EXPECT_NEAR(l.lean[0], 0.04, 1e-5);
    EXPECT_NEAR(l.lean[1], 0.0, 1e-9);
    EXPECT_NEAR(l.postureSpreadRelativeToGt[0], 1.0, 1e-6) << "a lean is not a spread";
    EXPECT_DOUBLE_EQ(report->posture[0].lean[0], 0.0);
    EXPECT_NEAR(report->posture[2].lean[0], 0.0, 1e-3);
    const PostureFigures& g = report->posture[0];
    const PostureFigures& w = report->posture[1];
    const PostureFigures& tr = report->posture[2];
    EXPECT_EQ(g.method, "GT");
    EXPECT_DOUBLE_EQ(g.spreadRelativeToGt[0], 1.0);
    EXPECT_NEAR(g.postureSpread[0], 0.022, 0.004);  // the sway's 0.03 + 0.01 rad sines
    // Pitch: the wandering head's posture spreads over twice the GT's, its motion does not.
    EXPECT_GT(w.postureSpreadRelativeToGt[0], 1.8);
    EXPECT_NEAR(w.motionSpreadRelativeToGt[0], 1.0, 0.05);
    // The trembling head's motion spreads more, its posture does not.
    EXPECT_GT(tr.motionSpreadRelativeToGt[0], 1.3);
    EXPECT_NEAR(tr.postureSpreadRelativeToGt[0], 1.0, 0.02);
    // No yaw or roll anywhere: no ratio.
    EXPECT_DOUBLE_EQ(g.spread[1], 0.0);
    EXPECT_TRUE(std::isnan(w.spreadRelativeToGt[1]));

    const Json j = cueReportJson(*report);
    ASSERT_EQ(j.at("posture").size(), 4u);
    EXPECT_NEAR(j.at("posture")[3].at("lean")[0].get<double>(), 0.04, 1e-5);
    EXPECT_NEAR(j.at("posture")[1].at("posture_spread_relative_to_gt")[0].get<double>(),
                w.postureSpreadRelativeToGt[0], 1e-9);
    const std::string md = cueReportMarkdown(*report, "fixture", "");
    EXPECT_NE(md.find("## Head posture"), std::string::npos);
    EXPECT_NE(md.find("| Wander | "), std::string::npos);
    EXPECT_NE(md.find("| +0.040 / +0.000 / +0.000 |"), std::string::npos) << md;
}

TEST(CueResponse, MirrorSmilesAfterLaughsAreFoundWithTheirLag) {
    const std::vector<SynthEvent> events = plantedCues("laugh", "mirror_smile", 4);
    Signals gt = idleListener(6);
    for (const SynthEvent& e : events)
        addSmile(gt, e.responseFrame);
    auto report = evaluateCueResponses({conversationOf(events, gt)}, {}, quickOptions());
    ASSERT_TRUE(report.ok()) << report.error().message;
    const CueFigures& g = figures(*report, "laugh", CueResponse::MirrorSmile, "GT", true);
    EXPECT_GT(g.auc.value, 0.95);
    EXPECT_GT(g.hitRate.value, 0.9);
    EXPECT_NEAR(g.latencyMedian.value, kLag, 2.0);
    // Nods do not answer laughs here.
    EXPECT_LT(figures(*report, "laugh", CueResponse::Nod, "GT").hitRate.value, 0.3);
}

TEST(CueResponse, WrongLengthIsAnErrorNamingMethodAndConversation) {
    const std::vector<SynthEvent> events = plantedCues("pause_onset", "nod", 2);
    const CueConversation conv = conversationOf(events, idleListener(1));
    auto r =
        evaluateCueResponses({conv}, {fixedMethod("Short", {MotionSequence(100)})}, quickOptions());
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::Mismatch);
    EXPECT_NE(r.error().message.find("Short on fixture"), std::string::npos) << r.error().message;
}

// A tiny synthetic corpus written once per test process.
const std::string& corpusDir() {
    static const std::string dir = [] {
        const std::string d = test::processScratchDir("cue-corpus");
        SynthConfig config;
        config.trainConversations = 1;
        config.testConversations = 2;
        config.conversationSeconds = 40;
        EXPECT_TRUE(writeCorpus(config, 7, d).ok());
        return d;
    }();
    return dir;
}

// The studio's per-cue verdicts: cues from a speech analysis, answers from fixed thresholds.
TEST(CueMarks, SpeechCuesAreSortedFramesOfPausesLaughsAndEmphasis) {
    SpeechAnalysis a;
    a.duration = 20;
    a.pauses = {{2.0, 2.5}, {9.0, 10.0}};
    SpeechAnalysis::Laugh laugh;
    laugh.start = 5.0;
    laugh.end = 6.2;
    a.laughs.push_back(laugh);
    AnalysedSyllable plain, loud;
    plain.peakTime = 1.0;
    plain.end = 1.1;
    loud.peakTime = 7.0;
    loud.end = 7.2;
    loud.emphasis = true;
    a.syllables = {plain, loud};
    const std::vector<SpeechCue> cues = speechCues(a, 30.0);
    ASSERT_EQ(cues.size(), 4u);
    EXPECT_EQ(cues[0].type, "pause_onset");
    EXPECT_EQ(cues[0].frame, 60);
    EXPECT_EQ(cues[0].endFrame, 75);
    EXPECT_EQ(cues[1].type, "laugh");
    EXPECT_EQ(cues[1].frame, 150);
    EXPECT_EQ(cues[2].type, "emphasis");
    EXPECT_EQ(cues[2].frame, 210);
    EXPECT_EQ(cues[3].frame, 270);
}

TEST(CueMarks, AnswersAreCountedPerCueWithTheirResponseAndLatency) {
    // Ten pause onsets every 600 frames; nods after the first six (lag 17), a smile after the
    // seventh, nothing after the rest; two laughs, one answered with a mirror smile.
    Signals s = idleListener(5);
    std::vector<SpeechCue> cues;
    for (int i = 0; i < 10; ++i) {
        const int onset = 300 + 600 * i;
        cues.push_back({"pause_onset", onset, onset + 20});
        if (i < 6)
            addNod(s, onset + kLag);
        else if (i == 6)
            addSmile(s, onset + kLag);
    }
    cues.push_back({"laugh", 3400, 3440});
    cues.push_back({"laugh", 4600, 4640});
    addSmile(s, 3400 + kLag);
    cues.push_back({"emphasis", 5000, 5005});
    cues.push_back({"pause_onset", kFrames - 30, kFrames - 10});  // its window runs past the end
    std::stable_sort(cues.begin(), cues.end(),
                     [](const SpeechCue& a, const SpeechCue& b) { return a.frame < b.frame; });
    const std::vector<CueVerdict> v = judgeCues(cues, toMotion(s));
    ASSERT_EQ(v.size(), cues.size());
    const CueTally pauses = tallyCues(v, "pause_onset");
    EXPECT_EQ(pauses.scored, 10);
    EXPECT_EQ(pauses.responded, 7);
    EXPECT_EQ(pauses.nods, 6);
    EXPECT_NEAR(pauses.medianLatency, kLag, 3);  // the nods' and the smile's onsets
    const CueTally laughs = tallyCues(v, "laugh");
    EXPECT_EQ(laughs.scored, 2);
    EXPECT_EQ(laughs.responded, 1);
    EXPECT_NEAR(laughs.medianLatency, kLag, 3);
    for (const CueVerdict& c : v) {
        if (c.cue.frame == 300) {
            EXPECT_TRUE(c.responded);
            EXPECT_EQ(c.response, CueResponse::Nod);
            EXPECT_NEAR(c.latency, kLag, 3);
        }
        if (c.cue.type == "emphasis") {
            EXPECT_TRUE(c.expected.empty());
            EXPECT_FALSE(c.responded);
        }
        if (c.cue.frame == kFrames - 30) {
            EXPECT_FALSE(c.scored);
        }
    }
    // The median of an even count is the lower middle value: onsets 5, 10, 20, 40 give 10.
    std::vector<CueVerdict> four;
    for (int lat : {40, 5, 20, 10}) {
        CueVerdict c;
        c.cue = {"laugh", 100, 120};
        c.scored = c.responded = true;
        c.latency = lat;
        four.push_back(c);
    }
    EXPECT_EQ(tallyCues(four, "laugh").medianLatency, 10);
    four.pop_back();  // 40, 5, 20: 20
    EXPECT_EQ(tallyCues(four, "laugh").medianLatency, 20);
    // A still listener answers nothing.
    MotionSequence still(kFrames);
    still.data().setZero();
    EXPECT_EQ(tallyCues(judgeCues(cues, still), "pause_onset").responded, 0);
    EXPECT_EQ(tallyCues(judgeCues(cues, still), "pause_onset").medianLatency, -1);
}

TEST(CueConversationFolders, SynthCorpusEndToEnd) {
    auto folders = findConversationFolders({corpusDir() + "/conversations/test"});
    ASSERT_TRUE(folders.ok()) << folders.error().message;
    ASSERT_EQ(folders->size(), 2u);
    auto convs = std::make_shared<std::vector<CueConversation>>();
    for (const std::string& f : *folders) {
        auto c = readCueConversation(f);
        ASSERT_TRUE(c.ok()) << c.error().message;
        EXPECT_FALSE(c->speakerAudio.samples.empty());
        convs->push_back(std::move(*c));
    }
    EXPECT_EQ(convs->at(0).id, "test/conv_000");
    EXPECT_EQ(convs->at(0).frames(), 1200);
    auto train = readCueConversation(corpusDir() + "/conversations/train/conv_000");
    ASSERT_TRUE(train.ok());
    auto pool = std::make_shared<std::vector<MotionSequence>>(1, train->listener);

    BaselineContext ctx;
    ctx.delayFrames = 17;
    auto mirror = baselineCueMethod("delayed_mirror", ctx, convs, nullptr, 1);
    ASSERT_TRUE(mirror.ok()) << mirror.error().message;
    auto synth = loadSynthConfig(corpusDir() + "/synth_config.json");
    ASSERT_TRUE(synth.ok()) << synth.error().message;
    auto planted = plantedPolicyCueMethod(convs, std::make_shared<const SynthConfig>(*synth), 5, 2);
    ASSERT_TRUE(planted.ok()) << planted.error().message;
    const CueMethod policy = *planted;
    std::vector<CueMethod> methods = {randomCueMethod(convs, pool, 3, 2), *mirror, policy};
    CueResponseOptions o = quickOptions();
    auto report = evaluateCueResponses(*convs, methods, o);
    ASSERT_TRUE(report.ok()) << report.error().message;
    EXPECT_EQ(report->methods,
              (std::vector<std::string>{"GT", "Random", "Delayed Mirror", "Planted policy"}));
    const CueFigures& g = figures(*report, "pause_onset", CueResponse::Nod, "GT", true);
    EXPECT_GT(g.cues, 3);
    EXPECT_GT(g.auc.value, 0.8);
    EXPECT_GT(g.hitRate.value, 0.6);
    EXPECT_EQ(figures(*report, "pause_onset", CueResponse::Nod, "Random").samples, 2);
    // The planted policy redrawn: another take of the GT's listener, as responsive over all
    // cues, but not the GT's own motion.
    const CueFigures& p = figures(*report, "pause_onset", CueResponse::Nod, "Planted policy");
    EXPECT_EQ(p.samples, 2);
    EXPECT_GT(p.auc.value, 0.75);
    auto redrawn = policy.listener(0, 0);
    ASSERT_TRUE(redrawn.ok()) << redrawn.error().message;
    EXPECT_EQ(redrawn->frames(), convs->at(0).frames());
    EXPECT_FALSE(redrawn->data() == convs->at(0).listener.data());
    EXPECT_TRUE(policy.listener(0, 0)->data() == redrawn->data());

    const std::string out = corpusDir() + "/report";
    ASSERT_TRUE(writeCueReport(*report, out, "Cues").ok());
    auto json = readJsonFile(out + "/cues.json");
    ASSERT_TRUE(json.ok());
    EXPECT_EQ((*json)["format"], "ls-cue-eval");
    EXPECT_EQ((*json)["rows"][0]["methods"][0]["per_conversation"].size(), 2u);
    std::ifstream md(out + "/cues.md");
    const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("## pause_onset x nod - all cues"), std::string::npos);
    EXPECT_NE(text.find("## pause_onset x nod - answered"), std::string::npos);
    EXPECT_NE(text.find("| Random (2 samples) |"), std::string::npos);
}

TEST(CueConversationFolders, ErrorsNameTheFile) {
    const std::string dir = test::processScratchDir("cue-errors");
    auto none = findConversationFolders({dir});
    ASSERT_FALSE(none.ok());
    EXPECT_NE(none.error().message.find(dir), std::string::npos);
    auto missing = readCueConversation(dir);
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("events.json"), std::string::npos);

    // A copy of a conversation whose event log claims another length.
    const std::string src = corpusDir() + "/conversations/test/conv_000";
    for (const char* f : {"listener_motion.npy", "speaker_motion.npy"})
        std::filesystem::copy_file(src + "/" + f, dir + "/" + f);
    auto log = readJsonFile(src + "/events.json");
    ASSERT_TRUE(log.ok());
    (*log)["frames"] = 999;
    ASSERT_TRUE(writeJsonFile(dir + "/events.json", *log).ok());
    auto bad = readCueConversation(dir);
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().code, ErrorCode::Mismatch);
    EXPECT_NE(bad.error().message.find(dir + "/events.json"), std::string::npos)
        << bad.error().message;
}

TEST(CueConversationFolders, ReadsTheDemoClipFolder) {
    auto demo = readCueConversation(std::string(LS_SOURCE_DIR) + "/resources/demo");
    ASSERT_TRUE(demo.ok()) << demo.error().message;
    EXPECT_EQ(demo->id, "demo");
    EXPECT_EQ(demo->speaker.frames(), demo->listener.frames());
    EXPECT_FALSE(demo->events.empty());
    EXPECT_TRUE(demo->speakerAudio.samples.empty());
    EXPECT_NE(demo->audioPath.find("speaker.mp4"), std::string::npos);
}

}  // namespace
}  // namespace ls
