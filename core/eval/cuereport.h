#pragma once

#include <string>

#include "core/base/json.h"
#include "core/base/result.h"
#include "core/eval/cueresponse.h"

namespace ls {

// Reports of the event-locked evaluation (cueresponse.h).

// Everything, machine-readable: {"format": "ls-cue-eval", "version": 1, "info": info,
// "options", "conversations", "methods": [{"name", "samples"}], "thresholds": {response: x},
// "rows": [{"cue", "response", "subset": "all" | "answered", "threshold",
// "planted_lag_median", "skipped_cues", "methods": [{"method", "overall": figures,
// "per_conversation": [figures + "conversation"]}]}]}; figures: "cues", "samples",
// "random_moments", "hits", "auc" / "hit_rate" / "false_alarm_rate" / "visible_hit_rate" /
// "visible_false_alarm_rate" / "latency_median" / "visible_latency_median" /
// "size_relative_to_gt" as {"value", "low", "high"}, "latency_q1", "latency_q3",
// "visible_latency_q1", "visible_latency_q3", "mean_size", "mean_random_size", "sample_auc".
// Undefined values are null. With variants, also "variants":
// [{"label", "methods"}] and per row "variants": [{"label", "bundles", and for "auc",
// "lowest_conversation_auc", "hit_rate", "false_alarm_rate", "visible_false_alarm_rate",
// "latency_median", "visible_latency_median", "size_relative_to_gt": {"mean", "lowest",
// "highest"} over the bundles}].
Json cueReportJson(const CueReport& report, const Json& info = Json::object());

// Readable tables: per (cue, response, subset) one row per method with n cues, AUC [CI], hit
// rate [CI], false-alarm rate [CI], visible hit / false-alarm rates, median latency [IQR], median
// visible latency [IQR] and size relative to GT [CI], then the
// per-conversation AUC / hit rate / n cues and, for methods with several samples, the
// per-sample AUCs; with variants, a last section of one table per row: each variant's figures
// as the mean [lowest, highest] over its bundles. `title` heads it; `notes` (Markdown) follow
// the title.
std::string cueReportMarkdown(const CueReport& report, const std::string& title,
                              const std::string& notes = "");

// Writes cues.json and cues.md into `dir` (created). Io errors name the file.
Status writeCueReport(const CueReport& report, const std::string& dir, const std::string& title,
                      const std::string& notes = "", const Json& info = Json::object());

}  // namespace ls
