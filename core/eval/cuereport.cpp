#include "core/eval/cuereport.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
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
        rows.push_back({{"cue", row.cue},
                        {"response", cueResponseName(row.response)},
                        {"subset", row.answeredOnly ? "answered" : "all"},
                        {"threshold", number(row.threshold)},
                        {"planted_lag_median", number(row.plantedLagMedian)},
                        {"skipped_cues", row.skippedCues},
                        {"methods", rowMethods}});
    }
    return {{"format", "ls-cue-eval"},
            {"version", 1},
            {"info", info},
            {"options", options},
            {"conversations", report.conversations},
            {"methods", methods},
            {"thresholds", thresholds},
            {"rows", rows}};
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
        s << ", " << (gt ? gt->randomMoments : 0) << " random moments, threshold "
          << thresholdText(row.response, row.threshold);
        if (std::isfinite(row.plantedLagMedian))
            s << ", planted lag median (event log) " << fmt(row.plantedLagMedian, "%g")
              << " frames";
        s << ".\n\n";
        s << "| method | n cues | AUC [CI] | hit rate [CI] | false alarms [CI] | visible hit / "
             "false alarms | latency median [IQR] | size rel. GT [CI] |\n";
        s << "| --- | ---: | --- | --- | --- | --- | --- | --- |\n";
        for (size_t i = 0; i < row.methods.size(); ++i) {
            const CueMethodResult& m = row.methods[i];
            const CueFigures& f = m.overall;
            std::string name = m.method;
            if (f.samples > 1)
                name += " (" + std::to_string(f.samples) + " samples)";
            std::string latency = fmt(f.latencyMedian.value, "%.1f");
            if (std::isfinite(f.latencyQ1))
                latency += " [" + fmt(f.latencyQ1, "%.1f") + ", " + fmt(f.latencyQ3, "%.1f") + "]";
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
