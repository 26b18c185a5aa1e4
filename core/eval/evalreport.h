#pragma once

#include <string>
#include <vector>

#include "core/base/json.h"
#include "core/base/result.h"
#include "core/eval/evaluator.h"

namespace ls {

// One row of the paper's Table 2 (ablations): which speaker inputs and components the variant
// has, and its scores: one bundle's, or with several training seeds of the variant their mean
// (meanOverSeeds) with each seed's scores in `seeds`.
struct AblationRow {
    std::string label;  // "NoVQ a+m", "m", "a", "a+m", "Full"
    bool audio = true, motion = true, vq = true, crossAttention = true;
    std::vector<std::string> bundles;  // bundle files (or ids), one per seed
    MethodScores scores;
    std::vector<MethodScores> seeds;  // empty for a row of one bundle
};

// Everything a report shows. `table1` holds the methods in display order (baselines, then the
// model); `reference` names the row the significance flags compare against ("Ours").
struct EvalReport {
    std::string title;
    std::string reference = "Ours";
    Json info = Json::object();  // model, data, split, counts, options, timings, command line
    MethodScores groundTruth;
    std::vector<MethodScores> table1;
    std::vector<AblationRow> table2;
    int trainingLag = 0;
    std::vector<double> trainingTlcc;
};

// The label and component flags of a bundle's variant (from its config: no_vq, speaker_input).
AblationRow ablationRowFor(bool noVq, const std::string& speakerInput);

// Table 1 in the paper's layout (Expression and Rotation blocks: L2, FD, variation, SI, P-FD,
// PCC; a GT row; FD and P-FD in the paper's units: 10^3 for expression, 10^2 for rotation), then
// the same with 95% intervals, then synchrony and diversity figures. Bold: the best value of a
// column where it differs significantly from the reference row (for the reference: from every
// other row); a dagger marks a row whose value differs significantly from the reference's.
std::string table1Markdown(const EvalReport& report);
// Table 2 (ablations) in the paper's layout, with the same conventions; "" without ablations.
// Rows with several seeds show the seed mean, and a last table the spread: mean [lowest,
// highest] of the seeds' values.
std::string table2Markdown(const EvalReport& report);
// Long format: table, method, block, metric, value, low, high, unit_scale,
// significant_vs_reference.
std::string reportCsv(const EvalReport& report);
Json reportJson(const EvalReport& report);

// Writes into `dir` (created): table1.md, table1.csv, report.json, tlcc.png and tlcc.svg (TLCC
// curves of GT / the reference / Mirror for the lip-curvature and nod signals), and table2.md /
// table2.csv when there are ablation rows. Io errors name the file.
Status writeReport(const EvalReport& report, const std::string& dir);

}  // namespace ls
