#include "core/eval/cuereport.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <limits>
#include <sstream>

#include "core/base/fileio.h"

namespace ls {

namespace {

Json number(double v) {
    return std::isfinite(v) ? Json(v) : Json();
}

Json estimateJson(const Estimate& e) {
    return {{"value", number(e.value)}, {"low", number(e.low)}, {"high", number(e.high)}};
}

Json figuresJson(const CueFigures& f) {
    Json sampleAuc = Json::array();
    for (double a : f.sampleAuc)
        sampleAuc.push_back(number(a));
    return {{"cues", f.cues},
            {"samples", f.samples},
            {"random_moments", f.randomMoments},
            {"hits", f.hits},
            {"auc", estimateJson(f.auc)},
            {"hit_rate", estimateJson(f.hitRate)},
            {"false_alarm_rate", estimateJson(f.falseAlarmRate)},
            {"visible_hit_rate", estimateJson(f.visibleHitRate)},
            {"visible_false_alarm_rate", estimateJson(f.visibleFalseAlarmRate)},
            {"latency_median", estimateJson(f.latencyMedian)},
            {"latency_q1", number(f.latencyQ1)},
            {"latency_q3", number(f.latencyQ3)},
            {"visible_latency_median", estimateJson(f.visibleLatencyMedian)},
            {"visible_latency_q1", number(f.visibleLatencyQ1)},
            {"visible_latency_q3", number(f.visibleLatencyQ3)},
            {"size_relative_to_gt", estimateJson(f.sizeRelativeToGt)},
            {"mean_size", number(f.meanSize)},
            {"mean_random_size", number(f.meanRandomSize)},
            {"sample_auc", sampleAuc}};
}

std::string fmt(double v, const char* format = "%.2f") {
    if (!std::isfinite(v))
        return "-";
    char buf[32];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}

// "0.93 [0.88, 0.97]"; "-" when undefined.
std::string withInterval(const Estimate& e, const char* format = "%.2f") {
    if (!std::isfinite(e.value))
        return "-";
    std::string s = fmt(e.value, format);
    if (std::isfinite(e.low))
        s += " [" + fmt(e.low, format) + ", " + fmt(e.high, format) + "]";
    return s;
}

std::string thresholdText(CueResponse r, double t) {
    return fmt(t, "%.4g") + (r == CueResponse::Nod ? " rad" : "");
}

std::string subsetTitle(const CueRow& row) {
    if (!row.answeredOnly)
        return "all cues";
    std::string log = row.response == CueResponse::MirrorSmile
                          ? "response mirror_smile or smile"
                          : std::string("response ") + cueResponseName(row.response);
    return std::string("answered: cues the planted listener answered (event log ") + log + ")";
}

// One figure of a variant's bundles: the mean of the finite values, the lowest and highest.
struct Spread {
    double mean = std::numeric_limits<double>::quiet_NaN();
    double lowest = std::numeric_limits<double>::quiet_NaN();
    double highest = std::numeric_limits<double>::quiet_NaN();
    int n = 0;
};

using FigureOf = double (*)(const CueMethodResult&);

double lowestConversationAuc(const CueMethodResult& m) {
    double lowest = std::numeric_limits<double>::quiet_NaN();
    for (const CueFigures& f : m.perConversation)
        if (std::isfinite(f.auc.value) && !(lowest <= f.auc.value))
            lowest = f.auc.value;
    return lowest;
}

// The figures summarised per variant, with their JSON keys and column titles.
struct VariantFigure {
    const char* key;
    const char* title;
    FigureOf get;
    const char* format;
};
const VariantFigure kVariantFigures[] = {
    {"auc", "AUC", [](const CueMethodResult& m) { return m.overall.auc.value; }, "%.2f"},
    {"lowest_conversation_auc", "lowest conversation AUC", lowestConversationAuc, "%.2f"},
    {"hit_rate", "hit rate", [](const CueMethodResult& m) { return m.overall.hitRate.value; },
     "%.2f"},
    {"false_alarm_rate", "false alarms",
     [](const CueMethodResult& m) { return m.overall.falseAlarmRate.value; }, "%.2f"},
    {"visible_false_alarm_rate", "visible false alarms",
     [](const CueMethodResult& m) { return m.overall.visibleFalseAlarmRate.value; }, "%.2f"},
    {"latency_median", "latency median",
     [](const CueMethodResult& m) { return m.overall.latencyMedian.value; }, "%.1f"},
    {"visible_latency_median", "visible latency",
     [](const CueMethodResult& m) { return m.overall.visibleLatencyMedian.value; }, "%.1f"},
    {"size_relative_to_gt", "size rel. GT",
     [](const CueMethodResult& m) { return m.overall.sizeRelativeToGt.value; }, "%.2f"},
};

Spread spreadOver(const CueRow& row, const CueVariant& variant, FigureOf get) {
    Spread s;
    double sum = 0;
    for (const std::string& name : variant.methods) {
        const CueMethodResult* m = nullptr;
        for (const CueMethodResult& r : row.methods)
            if (r.method == name)
                m = &r;
        const double v = m ? get(*m) : std::numeric_limits<double>::quiet_NaN();
        if (!std::isfinite(v))
            continue;
        sum += v;
        s.lowest = s.n ? std::min(s.lowest, v) : v;
        s.highest = s.n ? std::max(s.highest, v) : v;
        ++s.n;
    }
    if (s.n)
        s.mean = sum / s.n;
    return s;
}

std::string spreadText(const Spread& s, const char* format) {
    if (!s.n)
        return "-";
    std::string t = fmt(s.mean, format);
    if (s.n > 1)
        t += " [" + fmt(s.lowest, format) + ", " + fmt(s.highest, format) + "]";
    return t;
}

Json variantsJson(const CueRow& row, const std::vector<CueVariant>& variants) {
    Json out = Json::array();
    for (const CueVariant& v : variants) {
        Json j = {{"label", v.label}, {"bundles", v.methods.size()}};
        for (const VariantFigure& f : kVariantFigures) {
            const Spread s = spreadOver(row, v, f.get);
            j[f.key] = {{"mean", number(s.mean)},
                        {"lowest", number(s.lowest)},
                        {"highest", number(s.highest)}};
        }
        out.push_back(std::move(j));
    }
    return out;
}

std::string variantsMarkdown(const CueReport& report) {
    std::ostringstream s;
    s << "\n## Table 2 per cue: the variants\n\nEach figure: the mean over a variant's bundles "
         "(training seeds), [lowest, highest] with more than one.";
    for (const CueVariant& v : report.variants) {
        s << (&v == &report.variants.front() ? " " : "; ") << v.label << ":";
        for (const std::string& m : v.methods)
            s << " " << m;
    }
    s << ".\n";
    for (const CueRow& row : report.rows) {
        s << "\n### " << row.cue << " x " << cueResponseName(row.response) << " - "
          << (row.answeredOnly ? "answered" : "all cues") << "\n\n| variant | bundles |";
        for (const VariantFigure& f : kVariantFigures)
            s << " " << f.title << " |";
        s << "\n| --- | ---: |";
        for (size_t i = 0; i < std::size(kVariantFigures); ++i)
            s << " --- |";
        s << "\n";
        for (const CueVariant& v : report.variants) {
            s << "| " << v.label << " | " << v.methods.size() << " |";
            for (const VariantFigure& f : kVariantFigures)
                s << " " << spreadText(spreadOver(row, v, f.get), f.format) << " |";
            s << "\n";
        }
    }
    return s.str();
}

}  // namespace

Json cueReportJson(const CueReport& report, const Json& info) {
    const CueResponseOptions& o = report.options;
    Json options = {{"window_frames", o.windowFrames},
                    {"nod_offset_frames", o.nodOffsetFrames},
                    {"high_pass_frames", o.highPassFrames},
                    {"onset_high_pass_frames", o.onsetHighPassFrames},
                    {"baseline_frames", o.baselineFrames},
                    {"smile_column", o.smileColumn},
                    {"brow_column", o.browColumn},
                    {"random_moments", o.randomMoments},
                    {"separation_frames", o.separationFrames},
                    {"min_random_moments", o.minRandomMoments},
                    {"threshold_percentile", o.thresholdPercentile},
                    {"bootstrap", o.bootstrap},
                    {"level", o.level},
                    {"seed", o.seed}};
    Json methods = Json::array();
    for (size_t i = 0; i < report.methods.size(); ++i)
        methods.push_back(
            {{"name", report.methods[i]},
             {"samples", i < report.methodSamples.size() ? report.methodSamples[i] : 1}});
    Json thresholds = Json::object();
    const auto responses = cueResponses();
    for (size_t i = 0; i < responses.size() && i < report.thresholds.size(); ++i)
        thresholds[cueResponseName(responses[i])] = number(report.thresholds[i]);
    Json rows = Json::array();
    for (const CueRow& row : report.rows) {
        Json rowMethods = Json::array();
        for (const CueMethodResult& m : row.methods) {
            Json per = Json::array();
            for (size_t c = 0; c < m.perConversation.size(); ++c) {
                Json f = figuresJson(m.perConversation[c]);
                f["conversation"] = c < report.conversations.size() ? report.conversations[c] : "";
                per.push_back(std::move(f));
            }
            rowMethods.push_back({{"method", m.method},
                                  {"overall", figuresJson(m.overall)},
                                  {"per_conversation", per}});
        }
        Json r = {{"cue", row.cue},
                  {"response", cueResponseName(row.response)},
                  {"subset", row.answeredOnly ? "answered" : "all"},
                  {"threshold", number(row.threshold)},
                  {"planted_lag_median", number(row.plantedLagMedian)},
                  {"skipped_cues", row.skippedCues},
                  {"early_random_moments", row.earlyMoments},
                  {"methods", rowMethods}};
        if (!report.variants.empty())
            r["variants"] = variantsJson(row, report.variants);
        rows.push_back(std::move(r));
    }
    Json out = {{"format", "ls-cue-eval"},
                {"version", 1},
                {"info", info},
                {"options", options},
                {"conversations", report.conversations},
                {"methods", methods},
                {"thresholds", thresholds},
                {"rows", rows}};
    if (!report.variants.empty()) {
        Json variants = Json::array();
        for (const CueVariant& v : report.variants)
            variants.push_back({{"label", v.label}, {"methods", v.methods}});
        out["variants"] = variants;
    }
    auto axes = [](const std::array<double, 3>& v) {
        return Json::array({number(v[0]), number(v[1]), number(v[2])});
    };
    Json posture = Json::array();
    for (const PostureFigures& p : report.posture)
        posture.push_back({{"method", p.method},
                           {"spread", axes(p.spread)},
                           {"posture_spread", axes(p.postureSpread)},
                           {"motion_spread", axes(p.motionSpread)},
                           {"lean", axes(p.lean)},
                           {"spread_relative_to_gt", axes(p.spreadRelativeToGt)},
                           {"posture_spread_relative_to_gt", axes(p.postureSpreadRelativeToGt)},
                           {"motion_spread_relative_to_gt", axes(p.motionSpreadRelativeToGt)}});
    out["posture"] = posture;
    out["options"]["posture_frames"] = o.postureFrames;
    return out;
}

std::string cueReportMarkdown(const CueReport& report, const std::string& title,
                              const std::string& notes) {
    const CueResponseOptions& o = report.options;
    std::ostringstream s;
    s << "# " << title << "\n\n";
    if (!notes.empty())
        s << notes << "\n\n";
    s << report.conversations.size()
      << (report.conversations.size() == 1 ? " conversation" : " conversations")
      << "; response window " << o.windowFrames << " frames after the cue; up to "
      << o.randomMoments << " random moments per conversation and row, at least "
      << o.separationFrames << " frames from the row's cues and planted responses. Thresholds (the "
      << fmt(o.thresholdPercentile, "%g") << "th percentile of the GT's random-moment sizes): ";
    const auto responses = cueResponses();
    for (size_t i = 0; i < responses.size() && i < report.thresholds.size(); ++i)
        s << (i ? ", " : "") << cueResponseName(responses[i]) << " "
          << thresholdText(responses[i], report.thresholds[i]);
    s << ". Intervals: " << fmt(100 * o.level, "%g") << "% bootstrap percentile intervals over "
      << "cues (" << o.bootstrap << " resamples). Latency in frames after the cue (30 fps).\n";
    for (const CueRow& row : report.rows) {
        s << "\n## " << row.cue << " x " << cueResponseName(row.response) << " - "
          << subsetTitle(row) << "\n\n";
        const CueFigures* gt = row.methods.empty() ? nullptr : &row.methods.front().overall;
        s << (gt ? gt->cues : 0) << " cues";
        if (row.skippedCues > 0)
            s << " (" << row.skippedCues << " near the end skipped)";
        s << ", " << (gt ? gt->randomMoments : 0) << " random moments";
        if (row.earlyMoments > 0)
            s << " (" << row.earlyMoments << " in the first 2 s of their conversation)";
        s << ", threshold " << thresholdText(row.response, row.threshold);
        if (std::isfinite(row.plantedLagMedian))
            s << ", planted lag median (event log) " << fmt(row.plantedLagMedian, "%g")
              << " frames";
        s << ".\n\n";
        s << "| method | n cues | AUC [CI] | hit rate [CI] | false alarms [CI] | visible hit / "
             "false alarms | latency median [IQR] | visible latency [IQR] | size rel. GT [CI] |\n";
        s << "| --- | ---: | --- | --- | --- | --- | --- | --- | --- |\n";
        auto latencyText = [](const Estimate& median, double q1, double q3) {
            std::string t = fmt(median.value, "%.1f");
            if (std::isfinite(q1))
                t += " [" + fmt(q1, "%.1f") + ", " + fmt(q3, "%.1f") + "]";
            return t;
        };
        for (size_t i = 0; i < row.methods.size(); ++i) {
            const CueMethodResult& m = row.methods[i];
            const CueFigures& f = m.overall;
            std::string name = m.method;
            if (f.samples > 1)
                name += " (" + std::to_string(f.samples) + " samples)";
            const std::string latency =
                latencyText(f.latencyMedian, f.latencyQ1, f.latencyQ3) + " | " +
                latencyText(f.visibleLatencyMedian, f.visibleLatencyQ1, f.visibleLatencyQ3);
            s << "| " << name << " | " << f.cues << " | " << withInterval(f.auc) << " | "
              << withInterval(f.hitRate) << " | " << withInterval(f.falseAlarmRate) << " | "
              << fmt(f.visibleHitRate.value) << " / " << fmt(f.visibleFalseAlarmRate.value) << " | "
              << latency << " | " << withInterval(f.sizeRelativeToGt) << " |\n";
        }
        // Per conversation: AUC / hit rate (n cues).
        s << "\nPer conversation (AUC / hit rate / n cues / n random moments; no AUC with fewer "
             "than "
          << report.options.minRandomMoments << " random moments):\n\n| method |";
        for (const std::string& c : report.conversations)
            s << " " << c << " |";
        s << "\n| --- |";
        for (size_t c = 0; c < report.conversations.size(); ++c)
            s << " --- |";
        s << "\n";
        for (const CueMethodResult& m : row.methods) {
            s << "| " << m.method << " |";
            for (const CueFigures& f : m.perConversation)
                s << " " << fmt(f.auc.value) << " / " << fmt(f.hitRate.value) << " / " << f.cues
                  << " / " << f.randomMoments << " |";
            s << "\n";
        }
        for (const CueMethodResult& m : row.methods) {
            if (m.overall.sampleAuc.size() < 2)
                continue;
            s << "\nPer-sample AUC, " << m.method << ":";
            for (double a : m.overall.sampleAuc)
                s << " " << fmt(a);
            s << "\n";
        }
    }
    if (!report.posture.empty()) {
        s << "\n## Head posture\n\nThe spread (standard deviation over a conversation, mean over "
             "conversations and samples) of each head rotation axis in rad, split into the "
             "posture (the "
          << o.postureFrames
          << "-frame centred average) and the motion about it, each with its ratio to the "
             "GT's; the lean: the mean of each axis minus the GT listener's (signed, rad), where "
             "the head is held.\n\n| method | pitch | pitch posture | pitch motion | yaw | yaw "
             "posture | yaw motion | roll | roll posture | roll motion | lean pitch / yaw / roll "
             "|\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
        auto cell = [](double v, double relative) {
            return fmt(v, "%.3f") + " (" + fmt(relative, "%.2f") + "x)";
        };
        for (const PostureFigures& p : report.posture) {
            s << "| " << p.method << " |";
            for (size_t a = 0; a < 3; ++a)
                s << " " << cell(p.spread[a], p.spreadRelativeToGt[a]) << " | "
                  << cell(p.postureSpread[a], p.postureSpreadRelativeToGt[a]) << " | "
                  << cell(p.motionSpread[a], p.motionSpreadRelativeToGt[a]) << " |";
            s << " " << fmt(p.lean[0], "%+.3f") << " / " << fmt(p.lean[1], "%+.3f") << " / "
              << fmt(p.lean[2], "%+.3f") << " |\n";
        }
    }
    if (!report.variants.empty())
        s << variantsMarkdown(report);
    return s.str();
}

Status writeCueReport(const CueReport& report, const std::string& dir, const std::string& title,
                      const std::string& notes, const Json& info) {
    LS_TRY(makeDirectories(dir));
    const std::string base = (std::filesystem::path(dir) / "cues").string();
    LS_TRY(writeJsonFile(base + ".json", cueReportJson(report, info)));
    return writeFileAtomic(base + ".md", cueReportMarkdown(report, title, notes));
}

}  // namespace ls
