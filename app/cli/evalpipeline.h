#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/launcher.h"
#include "core/base/result.h"
#include "core/eval/evalreport.h"
#include "core/model/modelbundle.h"

namespace ls::cli {

// What `listener-cli eval` runs; shared with `listener-cli bench-eval --table`.
struct EvalPipelineOptions {
    std::string model;  // the model bundle ("Ours")
    std::string data;   // L2L channel folder
    std::string split = "test";
    std::string baselines = "all";       // "all", "none" or a comma-separated list of names
    std::vector<std::string> ablations;  // bundles for Table 2
    int samples = 1;
    int bootstrap = 200;
    uint64_t seed = 1;
    std::string out;               // report folder
    bool quiet = false;            // no tables on stdout
    bool savePredictions = false;  // every method's outputs as L2L splits under <out>/predictions
    // Synth config whose listener policy the "Planted policy" reference row redraws: "" = the
    // corpus' synth_config.json when there is one (Table 1: --data; per cue: the corpus the
    // conversations lie in), "none" = no such row.
    std::string policyConfig;
    // The sampling of Ours and the ablations (Table 1, Table 2 and per cue).
    double temperature = -1, topP = -1;  // <= 0: the bundle's
    double guidance = -1;                // < 0: the bundle's
    std::string clipEdges;               // "held" or "mean"; "": each bundle's
    // Factored codes' face sampling (sampling.face_temperature_scale / face_guidance_scale),
    // for Ours and the factored ablations; < 0: each bundle's.
    double faceTemperatureScale = -1, faceGuidanceScale = -1;
    // Ranks that share the work: each predicts its share of the test sequences (or
    // conversations) for every method, rank 0 gathers them and scores the whole set (the same
    // report as one process).
    ParallelOptions parallel;
};

// What `listener-cli eval --conversations` adds: the event-locked (per cue) evaluation over
// whole conversations (docs/evaluation.md, "Event-locked evaluation (per cue)"). The model,
// samples, bootstrap, seed, baselines, report folder and quiet flag come from
// EvalPipelineOptions (the model is optional there); `data` optionally names the L2L corpus
// whose train split fits the baselines.
struct CueEvalCliOptions {
    std::vector<std::string> conversations;  // conversation folders or folders of conv_*
    std::string trainConversations;          // for Random; "" = found beside the conversations
    int randomMoments = 200;                 // per conversation and row
    int windowFrames = 60;                   // response window (and random-moment separation)
};

// Runs the per-cue evaluation, prints its tables, writes cues.json / cues.md. Exit code 0 / 1.
int runCueEval(const EvalPipelineOptions& options, const CueEvalCliOptions& cue);

// The --ablations bundles of Table 2, loaded, with each one's variant (ablationRowFor: label and
// component marks, no scores) and method name: its label when it is the only bundle of its variant,
// "<label> bundle <i>" otherwise (i from 1 in the order given; Full bundles from 2, the --model
// being Full's first).
// `rows` are the Table 2 rows they make (label and marks, no scores): one per variant in the
// order the variants first appear, Full (the --model's, then its bundles here) last.
struct Ablations {
    std::vector<std::shared_ptr<ModelBundle>> bundles;
    std::vector<std::string> methodNames;  // per bundle
    std::vector<size_t> rowOf;             // per bundle: its row in `rows`
    std::vector<AblationRow> rows;
};
// Loads `options.ablations`; errors name the file (a file given twice, also as --model: each
// bundle of a row counts as one training seed).
Result<Ablations> loadAblations(const EvalPipelineOptions& options);

// The sampling that options' --temperature / --top-p / --guidance give bundle `b` (read from
// `path`, named in errors): nullopt when none is given (the bundle's own), an error for a
// guidance scale the bundle was not trained for.
Result<std::optional<SamplingParams>> samplingOverride(const EvalPipelineOptions& options,
                                                       const ModelBundle& b,
                                                       const std::string& path);
// A note for the report saying which sampling replaced the bundles' ("" when none did).
std::string samplingNote(const SamplingParams& sampling, bool withAblations);
// --clip-edges, --face-temperature-scale, --face-guidance-scale: set bundle `b`'s clip edges and
// (factored codes) face sampling in memory, nothing for those not given. An error naming `path`
// when Ours (`ours`) has one codebook and a face option was given; an ablation with one codebook
// keeps its sampling.
Status applyBundleOverrides(const EvalPipelineOptions& options, ModelBundle& b,
                            const std::string& path, bool ours);
std::string clipEdgesNote(const EvalPipelineOptions& options, bool withAblations);
// "Ours: face codes at 1.7x the temperature, 0.5 of the guidance" for a factored bundle `b` ("" for
// one with a single codebook), "Ours and the factored ablations: ..." where options' face
// options reached ablations too: what the reports record beside the sampling, whether or not
// an option replaced the bundle's.
std::string faceSamplingNote(const EvalPipelineOptions& options, const ModelBundle& b,
                             bool withAblations);

// "a,b,,c" -> {"a", "b", "c"} (the --baselines lists).
std::vector<std::string> splitCommaList(const std::string& s);

// Runs the evaluation and writes the report; prints a progress line on stderr and a run-time
// summary. Returns the process exit code (0 ok, 1 failure). `seconds` receives the wall time.
int runEvalPipeline(const EvalPipelineOptions& options, double* seconds = nullptr);

}  // namespace ls::cli
