#include "core/eval/evalreport.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <sstream>

#include "core/base/fileio.h"
#include "core/eval/lineplot.h"
#include "core/plot/png.h"

namespace ls {

namespace {

const char* const kMetrics[] = {"l2", "fd", "variation", "si", "pfd", "pcc"};

double unitScale(const std::string& block, const std::string& metric) {
    if (metric == "fd" || metric == "pfd")
        return block == "expression" ? 1e3 : 1e2;
    return 1.0;
}

std::string fmt(double v) {
    if (!std::isfinite(v))
        return "-";
    char buf[32];
    const double a = std::fabs(v);
    if (a >= 100)
        std::snprintf(buf, sizeof buf, "%.1f", v);
    else if (a >= 0.1 || a == 0)
        std::snprintf(buf, sizeof buf, "%.2f", v);
    else
        std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

const Estimate* find(const MethodScores& m, const std::string& key) {
    const auto it = m.metrics.find(key);
    return it == m.metrics.end() ? nullptr : &it->second;
}

bool isSignificant(const MethodScores& m, const std::string& key) {
    const auto it = m.significant.find(key);
    return it != m.significant.end() && it->second;
}

// Row index of the best value in a column, -1 if none.
int bestRow(const std::vector<const MethodScores*>& rows, const MethodScores& gt,
            const std::string& key) {
    int best = -1;
    double bestScore = 0;
    const Estimate* g = find(gt, key);
    for (size_t i = 0; i < rows.size(); ++i) {
        const Estimate* e = find(*rows[i], key);
        if (!e || !std::isfinite(e->value))
            continue;
        double score = e->value;
        if (!lowerIsBetter(key)) {
            if (!g || !std::isfinite(g->value))
                continue;
            score = std::fabs(e->value - g->value);
        }
        if (best < 0 || score < bestScore) {
            best = int(i);
            bestScore = score;
        }
    }
    return best;
}

std::string tableRows(const std::vector<std::pair<std::string, const MethodScores*>>& rows,
                      const MethodScores& gt, const std::string& reference, bool intervals,
                      const std::function<std::string(size_t)>& prefix) {
    std::vector<const MethodScores*> methods;
    for (const auto& r : rows)
        methods.push_back(r.second);
    int refRow = -1;
    for (size_t i = 0; i < rows.size(); ++i)
        if (rows[i].second->name == reference)
            refRow = int(i);
    std::ostringstream s;
    // GT row: variation, SI, PCC only.
    s << "| *GT* " << prefix(size_t(-1));
    for (const char* block : {"expression", "rotation"})
        for (const char* metric : kMetrics) {
            const std::string key = std::string(block) + "." + metric;
            const Estimate* e = find(gt, key);
            s << "| ";
            if (e && (std::string(metric) == "variation" || std::string(metric) == "si" ||
                      std::string(metric) == "pcc")) {
                s << fmt(e->value);
                if (intervals && std::isfinite(e->low))
                    s << " [" << fmt(e->low) << ", " << fmt(e->high) << "]";
            }
            s << " ";
        }
    s << "|\n";
    for (size_t i = 0; i < rows.size(); ++i) {
        s << "| " << rows[i].first << " " << prefix(i);
        for (const char* block : {"expression", "rotation"})
            for (const char* metric : kMetrics) {
                const std::string key = std::string(block) + "." + metric;
                const Estimate* e = find(*rows[i].second, key);
                const double scale = unitScale(block, metric);
                std::string cell = e ? fmt(e->value / scale) : "-";
                if (e && intervals && std::isfinite(e->low))
                    cell += " [" + fmt(e->low / scale) + ", " + fmt(e->high / scale) + "]";
                const int best = bestRow(methods, gt, key);
                bool bold = false;
                if (best == int(i) && e && std::isfinite(e->value)) {
                    if (int(i) == refRow) {
                        bold = true;
                        for (size_t j = 0; j < rows.size(); ++j)
                            if (j != i && find(*rows[j].second, key) &&
                                std::isfinite(find(*rows[j].second, key)->value) &&
                                !isSignificant(*rows[j].second, key))
                                bold = false;
                    } else {
                        bold = refRow >= 0 && isSignificant(*rows[i].second, key);
                    }
                }
                if (bold && cell != "-")
                    cell = "**" + cell + "**";
                if (int(i) != refRow && refRow >= 0 && isSignificant(*rows[i].second, key))
                    cell += " †";
                s << "| " << cell << " ";
            }
        s << "|\n";
    }
    return s.str();
}

std::string header(const std::string& lead, const std::string& leadAlign) {
    std::ostringstream s;
    s << "| " << lead
      << " | Expr L2 ↓ | Expr FD ↓ (10³) | Expr variation | Expr SI | Expr P-FD ↓ (10³) | Expr PCC "
         "| Rot L2 ↓ | Rot FD ↓ (10²) | Rot variation | Rot SI | Rot P-FD ↓ (10²) | Rot PCC |\n";
    s << "| " << leadAlign << std::string() << " |";
    for (int i = 0; i < 12; ++i)
        s << " ---: |";
    s << "\n";
    return s.str();
}

std::string conventions() {
    return "↓: lower is better; no arrow: closer to GT is better. **Bold**: the best value of a "
           "column where it differs significantly from the reference row (for the reference row: "
           "from every other row); †: differs significantly from the reference row (paired "
           "bootstrap, 95%). FD and P-FD in the units of the header.\n";
}

std::string synchronyTable(const std::vector<std::pair<std::string, const MethodScores*>>& rows,
                           const MethodScores& gt) {
    std::string out =
        "| Method | TLCC peak lip (frames) | TLCC peak nod (frames) | mean abs TLCC offset lip | "
        "mean abs TLCC offset nod | rPCC lip | rPCC nod | div. across samples expr | div. "
        "across samples rot | div. across speakers expr | div. across speakers rot |\n| --- |";
    for (int i = 0; i < 10; ++i)
        out += " ---: |";
    out += "\n";
    auto cell = [](const MethodScores& m, const std::string& key) {
        const Estimate* e = find(m, key);
        if (!e || !std::isfinite(e->value))
            return std::string("-");
        return fmt(e->value) + " [" + fmt(e->low) + ", " + fmt(e->high) + "]";
    };
    std::vector<std::pair<std::string, const MethodScores*>> all = {{"*GT*", &gt}};
    all.insert(all.end(), rows.begin(), rows.end());
    for (const auto& [label, m] : all) {
        out += "| " + label;
        for (const char* key :
             {"expression.tlcc_peak", "rotation.tlcc_peak", "expression.tlcc_offset",
              "rotation.tlcc_offset", "expression.rpcc", "rotation.rpcc", "expression.div_samples",
              "rotation.div_samples", "expression.div_speakers", "rotation.div_speakers"})
            out += " | " + cell(*m, key);
        out += " |\n";
    }
    return out;
}

Json scoresJson(const MethodScores& m) {
    Json j = Json::object();
    j["name"] = m.name;
    j["stochastic"] = m.stochastic;
    j["samples"] = m.samples;
    j["seconds"] = m.seconds;
    Json metrics = Json::object();
    for (const auto& [key, e] : m.metrics) {
        Json v = Json::object();
        auto num = [](double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); };
        v["value"] = num(e.value);
        v["low"] = num(e.low);
        v["high"] = num(e.high);
        const auto sig = m.significant.find(key);
        if (sig != m.significant.end())
            v["significant_vs_reference"] = sig->second;
        metrics[key] = v;
    }
    j["metrics"] = metrics;
    j["tlcc_lip"] = m.tlccExpression;
    j["tlcc_nod"] = m.tlccRotation;
    return j;
}

void csvRows(std::ostringstream& s, const std::string& table, const MethodScores& m) {
    for (const auto& [key, e] : m.metrics) {
        const std::string block = key.substr(0, key.find('.'));
        const std::string metric = key.substr(key.find('.') + 1);
        const auto sig = m.significant.find(key);
        auto num = [](double x) {
            char buf[40];
            std::snprintf(buf, sizeof buf, "%.10g", x);
            return std::isfinite(x) ? std::string(buf) : std::string();
        };
        s << table << "," << '"' << m.name << '"' << "," << block << "," << metric << ","
          << num(e.value) << "," << num(e.low) << "," << num(e.high) << ","
          << unitScale(block, metric) << ","
          << (sig == m.significant.end() ? "" : (sig->second ? "true" : "false")) << "\n";
    }
}

std::string seedCounts(const EvalReport& report) {
    std::string out;
    for (const AblationRow& r : report.table2) {
        if (!out.empty())
            out += ", ";
        out += r.label + " " + std::to_string(std::max<size_t>(1, r.seeds.size()));
    }
    return out;
}

// A row's seed spread as scores: each metric's seed mean with the lowest and highest seed's value
// as bounds (a row of one bundle: its value, no bounds); no significance.
MethodScores seedSpread(const AblationRow& row) {
    MethodScores out;
    out.name = row.scores.name;
    for (const auto& [key, e] : row.scores.metrics) {
        Estimate spread{e.value, std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::quiet_NaN()};
        for (const MethodScores& s : row.seeds) {
            const auto it = s.metrics.find(key);
            const double v =
                it == s.metrics.end() ? std::numeric_limits<double>::quiet_NaN() : it->second.value;
            spread.low = std::isnan(spread.low) ? v : std::min(spread.low, v);
            spread.high = std::isnan(spread.high) ? v : std::max(spread.high, v);
        }
        out.metrics[key] = spread;
    }
    return out;
}

}  // namespace

AblationRow ablationRowFor(bool noVq, const std::string& speakerInput) {
    AblationRow r;
    r.vq = !noVq;
    r.audio = speakerInput != "motion";
    r.motion = speakerInput != "audio";
    r.crossAttention = speakerInput == "cross_attention";
    if (noVq)
        r.label = std::string("NoVQ ") + (speakerInput == "audio"    ? "a"
                                          : speakerInput == "motion" ? "m"
                                                                     : "a+m");
    else if (speakerInput == "audio")
        r.label = "a";
    else if (speakerInput == "motion")
        r.label = "m";
    else if (speakerInput == "concat")
        r.label = "a+m";
    else
        r.label = "Full";
    return r;
}

std::string table1Markdown(const EvalReport& report) {
    std::vector<std::pair<std::string, const MethodScores*>> rows;
    for (const MethodScores& m : report.table1)
        rows.push_back({m.name, &m});
    const auto none = [](size_t) { return std::string(); };
    std::ostringstream s;
    s << "## Table 1: baselines\n\n"
      << header("Method", "---")
      << tableRows(rows, report.groundTruth, report.reference, false, none) << "\n"
      << conventions() << "\n### With 95% bootstrap intervals\n\n"
      << header("Method", "---")
      << tableRows(rows, report.groundTruth, report.reference, true, none)
      << "\n### Synchrony and diversity\n\n"
      << "TLCC: pooled speaker -> listener correlation over lags 0.."
      << (report.groundTruth.tlccExpression.empty()
              ? 0
              : int(report.groundTruth.tlccExpression.size()) - 1)
      << " frames (lip curvature; head pitch for nods); offsets: per sequence, signed lags; "
         "diversity: mean squared distance per value (stochastic methods with several samples "
         "only).\n\n"
      << synchronyTable(rows, report.groundTruth)
      << "\nDelayed Mirror delay (TLCC peak of the lip signal on the training set): "
      << report.trainingLag << " frames.\n";
    return s.str();
}

std::string table2Markdown(const EvalReport& report) {
    if (report.table2.empty())
        return "";
    std::vector<std::pair<std::string, const MethodScores*>> rows;
    for (const AblationRow& r : report.table2)
        rows.push_back({r.label, &r.scores});
    auto flags = [&](size_t i) {
        if (i >= report.table2.size())
            return std::string("| | | | ");
        const AblationRow& r = report.table2[i];
        auto mark = [](bool b) { return std::string(b ? "✓" : "✗"); };
        return "| " + mark(r.audio) + " | " + mark(r.motion) + " | " + mark(r.vq) + " | " +
               (r.vq ? mark(r.crossAttention) : std::string("-")) + " ";
    };
    std::string h = header("Variant | audio | motion | VQ | CA", "--- | :-: | :-: | :-: | :-:");
    std::ostringstream s;
    std::string reference = report.reference;
    for (const AblationRow& r : report.table2)
        if (r.label == "Full")
            reference = r.scores.name;
    size_t seeded = 0;
    for (const AblationRow& r : report.table2)
        seeded = std::max(seeded, r.seeds.size());
    s << "## Table 2: ablations\n\n";
    if (seeded > 1)
        s << "Rows trained with several seeds show the mean over their seeds (seeds per row: "
          << seedCounts(report)
          << "); the intervals and significance marks are those of that "
             "mean over resampled test sequences, the seeds' spread is the last table.\n\n";
    s << h << tableRows(rows, report.groundTruth, reference, false, flags) << "\n"
      << conventions() << "\n### With 95% bootstrap intervals\n\n"
      << h << tableRows(rows, report.groundTruth, reference, true, flags);
    if (seeded > 1) {
        // Spread rows: the mean with the lowest and highest seed as its bounds, no marks.
        std::vector<MethodScores> spread;
        for (const AblationRow& r : report.table2)
            spread.push_back(seedSpread(r));
        std::vector<std::pair<std::string, const MethodScores*>> spreadRows;
        for (size_t i = 0; i < spread.size(); ++i)
            spreadRows.push_back({report.table2[i].label, &spread[i]});
        MethodScores gt = report.groundTruth;  // its value only: it has no seeds
        for (auto& [key, e] : gt.metrics)
            e.low = e.high = std::numeric_limits<double>::quiet_NaN();
        s << "\n### Spread over training seeds: mean [lowest, highest seed]\n\n"
          << h << tableRows(spreadRows, gt, reference, true, flags);
    }
    return s.str();
}

std::string reportCsv(const EvalReport& report) {
    std::ostringstream s;
    s << "table,method,block,metric,value,low,high,unit_scale,significant_vs_reference\n";
    csvRows(s, "gt", report.groundTruth);
    for (const MethodScores& m : report.table1)
        csvRows(s, "table1", m);
    for (const AblationRow& r : report.table2) {
        csvRows(s, "table2", r.scores);
        for (size_t i = 0; i < r.seeds.size(); ++i) {  // "<label> bundle <i>", from 1
            MethodScores seed = r.seeds[i];
            seed.name = r.label + " bundle " + std::to_string(i + 1);
            csvRows(s, "table2_seed", seed);
        }
    }
    return s.str();
}

Json reportJson(const EvalReport& report) {
    Json j = Json::object();
    j["format"] = "listener-studio/eval-report";
    j["version"] = 1;
    j["title"] = report.title;
    j["reference"] = report.reference;
    j["info"] = report.info;
    j["units"] = Json{{"expression.fd", 1e3},
                      {"expression.pfd", 1e3},
                      {"rotation.fd", 1e2},
                      {"rotation.pfd", 1e2}};
    j["ground_truth"] = scoresJson(report.groundTruth);
    Json t1 = Json::array();
    for (const MethodScores& m : report.table1)
        t1.push_back(scoresJson(m));
    j["table1"] = t1;
    Json t2 = Json::array();
    for (const AblationRow& r : report.table2) {
        Json row = scoresJson(r.scores);
        row["label"] = r.label;
        row["bundles"] = r.bundles;
        Json seeds = Json::array();
        for (const MethodScores& seed : r.seeds)
            seeds.push_back(scoresJson(seed));
        row["seeds"] = seeds;
        row["audio"] = r.audio;
        row["motion"] = r.motion;
        row["vq"] = r.vq;
        row["cross_attention"] = r.crossAttention;
        t2.push_back(row);
    }
    j["table2"] = t2;
    j["training_lag_frames"] = report.trainingLag;
    j["training_tlcc_lip"] = report.trainingTlcc;
    return j;
}

Status writeReport(const EvalReport& report, const std::string& dir) {
    LS_TRY(makeDirectories(dir));
    const std::filesystem::path d(dir);
    const std::string note = report.title.empty() ? std::string() : "# " + report.title + "\n\n";
    LS_TRY(writeFileAtomic((d / "table1.md").string(), note + table1Markdown(report)));
    LS_TRY(writeFileAtomic((d / "table1.csv").string(), reportCsv(report)));
    LS_TRY(writeJsonFile((d / "report.json").string(), reportJson(report)));
    if (!report.table2.empty()) {
        LS_TRY(writeFileAtomic((d / "table2.md").string(), note + table2Markdown(report)));
        LS_TRY(writeFileAtomic((d / "table2.csv").string(), reportCsv(report)));
    }
    // TLCC figure: GT, the reference, Mirror.
    std::vector<PlotPanel> panels(2);
    panels[0].title = "TLCC lip curvature";
    panels[1].title = "TLCC nod (pitch)";
    for (PlotPanel& p : panels)
        p.xLabel = "lag (frames)";
    auto add = [&](const MethodScores& m, const std::string& label, std::array<uint8_t, 3> c) {
        panels[0].series.push_back({label, m.tlccExpression, c});
        panels[1].series.push_back({label, m.tlccRotation, c});
    };
    add(report.groundTruth, "GT", {20, 20, 20});
    for (const MethodScores& m : report.table1) {
        if (m.name == report.reference)
            add(m, m.name, {214, 39, 40});
        else if (m.name == "Mirror")
            add(m, m.name, {31, 119, 180});
    }
    LS_TRY(writePng((d / "tlcc.png").string(), renderLinePlot(panels)));
    LS_TRY(writeFileAtomic((d / "tlcc.svg").string(), linePlotSvg(panels)));
    return {};
}

}  // namespace ls
