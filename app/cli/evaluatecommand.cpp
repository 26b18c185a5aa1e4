// listener-cli eval (alias: evaluate): the paper's evaluation suite on an L2L split, or with
// --conversations the event-locked (per cue) evaluation (cueevalcommand.cpp).
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include "app/cli/cliprogress.h"
#include "app/cli/commands.h"
#include "app/cli/evalpipeline.h"
#include "core/base/json.h"
#include "core/eval/baselines.h"
#include "core/eval/evalreport.h"
#include "core/eval/evaluator.h"
#include "core/eval/modelmethod.h"
#include "core/eval/plantedpolicy.h"
#include "core/model/job.h"
#include "core/model/modelbundle.h"
#include "core/synth/synthconfig.h"

namespace fs = std::filesystem;

namespace ls::cli {

Result<std::optional<SamplingParams>> samplingOverride(const EvalPipelineOptions& options,
                                                       const ModelBundle& b,
                                                       const std::string& path) {
    if (options.temperature <= 0 && options.topP <= 0 && options.guidance < 0)
        return std::optional<SamplingParams>();
    SamplingParams sampling = b.config().sampling;
    if (options.temperature > 0)
        sampling.temperature = options.temperature;
    if (options.topP > 0)
        sampling.topP = options.topP;
    if (options.guidance >= 0) {
        LS_TRY(b.config().checkGuidance(options.guidance, path));
        sampling.guidance = options.guidance;
    }
    return std::optional<SamplingParams>(sampling);
}

Status applyBundleOverrides(const EvalPipelineOptions& options, ModelBundle& b,
                            const std::string& path, bool ours) {
    if (auto edges = parseClipEdges(options.clipEdges, "--clip-edges"); edges.ok())
        b.setClipEdges(*edges);
    if (b.config().vq.faceCodes > 0 || ours)
        LS_TRY(b.setFaceSampling(options.faceTemperatureScale, options.faceGuidanceScale, path));
    return {};
}

std::string faceSamplingNote(const EvalPipelineOptions& options, const ModelBundle& b,
                             bool withAblations) {
    const ModelConfig& c = b.config();
    if (c.vq.faceCodes <= 0)
        return "";
    const bool given = options.faceTemperatureScale >= 0 || options.faceGuidanceScale >= 0;
    char text[200];
    std::snprintf(text, sizeof text, "%s: face codes at %gx the temperature, %g of the guidance",
                  given && withAblations ? "Ours and the factored ablations" : "Ours",
                  c.faceTemperatureScale, c.faceGuidanceScale);
    return text;
}

std::string clipEdgesNote(const EvalPipelineOptions& options, bool withAblations) {
    return std::string(withAblations ? "Ours and the ablations" : "Ours") + " generated with " +
           options.clipEdges + " clip edges";
}

std::string samplingNote(const SamplingParams& sampling, bool withAblations) {
    char text[160];
    std::snprintf(text, sizeof text, "%s sampled at temperature %g, top-p %g, guidance %g",
                  withAblations ? "Ours and the ablations" : "Ours", sampling.temperature,
                  sampling.topP, sampling.guidance);
    return text;
}

std::vector<std::string> splitCommaList(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty())
            out.push_back(item);
    return out;
}

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

// "NN motion" -> "nn_motion": a folder name for a method.
std::string methodFolder(const std::string& method) {
    std::string out;
    for (char c : method) {
        if (std::isalnum(static_cast<unsigned char>(c)))
            out += char(std::tolower(static_cast<unsigned char>(c)));
        else if (!out.empty() && out.back() != '_')
            out += '_';
    }
    while (!out.empty() && out.back() == '_')
        out.pop_back();
    return out.empty() ? "method" : out;
}

// Writes one sample of a method's predictions as an L2L split beside the speaker inputs it was
// given: <out>/predictions/<method>/sample_<s>/<split>/, and lists it in `index`.
Status savePredictionSplit(const EvalPipelineOptions& o, const L2LSplit& test,
                           const std::string& method, int sample,
                           const std::vector<MotionSequence>& predictions, Json& index) {
    L2LSplit out = test;  // the speaker arrays and bookkeeping as evaluated
    out.listener.clear();
    out.listener.reserve(size_t(test.count) * size_t(test.frames) * kMotionDims);
    for (const MotionSequence& m : predictions)
        for (int t = 0; t < m.frames(); ++t)
            for (int c = 0; c < kMotionDims; ++c)
                out.listener.push_back(m.data()(t, c));
    const std::string folder = methodFolder(method) + "/sample_" + std::to_string(sample);
    const std::string channel = (fs::path(o.out) / "predictions" / folder).string();
    LS_TRY(writeL2LSplit(channel, o.split, out));
    index.push_back({{"method", method}, {"sample", sample}, {"folder", folder}});
    return {};
}

int fail(const std::string& message) {
    std::fprintf(stderr, "listener-cli eval: %s\n", message.c_str());
    return 1;
}

// A method whose predictions were computed beforehand (by the ranks of a job).
class PrecomputedMethod final : public ListenerMethod {
public:
    PrecomputedMethod(std::string name, bool stochastic,
                      std::map<std::pair<int, int>, MotionSequence> predictions)
        : m_name(std::move(name)),
          m_stochastic(stochastic),
          m_predictions(std::move(predictions)) {}
    std::string name() const override { return m_name; }
    bool stochastic() const override { return m_stochastic; }
    Result<MotionSequence> predict(const EvalInput& input, int sample) override {
        auto it = m_predictions.find({input.index, sample});
        if (it == m_predictions.end())
            return makeError(ErrorCode::Internal, m_name + ": no prediction for test sequence " +
                                                      std::to_string(input.index));
        return it->second;
    }

private:
    std::string m_name;
    bool m_stochastic;
    std::map<std::pair<int, int>, MotionSequence> m_predictions;
};

// With several ranks: each predicts the test sequences i with i mod N == its rank (every
// sample), rank 0 gathers them all. Rank 0 gets a method that replays them (scored as one
// process would score `method`), the others nullptr; an error names the rank that failed.
Result<std::unique_ptr<ListenerMethod>> shareOut(Job& job, ListenerMethod& method,
                                                 const Evaluator& evaluator, int samples) {
    const int draws = method.stochastic() ? samples : 1;
    std::string blob, failure;
    for (int i = 0; i < evaluator.testCount() && failure.empty(); ++i) {
        if (!job.owns(size_t(i)))
            continue;
        for (int s = 0; s < draws; ++s) {
            auto m = method.predict(evaluator.input(i), s);
            if (!m.ok()) {
                failure = m.error().message;
                break;
            }
            const int32_t head[3] = {int32_t(i), int32_t(s), int32_t(m->frames())};
            blob.append(reinterpret_cast<const char*>(head), sizeof(head));
            blob.append(reinterpret_cast<const char*>(m->data().data()),
                        size_t(m->data().size()) * sizeof(float));
        }
    }
    LS_ASSIGN_OR_RETURN(const std::vector<std::string> parts,
                        job.allGather(failure.empty() ? "M" + blob : "E" + failure,
                                      "gathering the predictions of " + method.name()));
    for (size_t r = 0; r < parts.size(); ++r)
        if (parts[r].empty() || parts[r][0] != 'M')
            return makeError(ErrorCode::Internal,
                             "rank " + std::to_string(r) + ": " + parts[r].substr(1));
    if (job.rank() != 0)
        return std::unique_ptr<ListenerMethod>();
    std::map<std::pair<int, int>, MotionSequence> predictions;
    for (const std::string& part : parts) {
        size_t at = 1;
        while (at + 3 * sizeof(int32_t) <= part.size()) {
            int32_t head[3];
            std::memcpy(head, part.data() + at, sizeof(head));
            at += sizeof(head);
            const size_t bytes = size_t(std::max(head[2], 0)) * kMotionDims * sizeof(float);
            if (at + bytes > part.size())
                break;
            MotionMatrix data(head[2], kMotionDims);
            std::memcpy(data.data(), part.data() + at, bytes);
            at += bytes;
            predictions[{head[0], head[1]}] = MotionSequence(std::move(data), kDefaultFps);
        }
    }
    return std::unique_ptr<ListenerMethod>(std::make_unique<PrecomputedMethod>(
        method.name(), method.stochastic(), std::move(predictions)));
}

}  // namespace

Result<Ablations> loadAblations(const EvalPipelineOptions& o) {
    Ablations out;
    std::vector<AblationRow> variants;  // per bundle
    for (size_t i = 0; i < o.ablations.size(); ++i) {
        const std::string& path = o.ablations[i];
        if (std::count(o.ablations.begin(), o.ablations.begin() + long(i), path) ||
            fs::path(path) == fs::path(o.model))
            return makeError(ErrorCode::InvalidArgument,
                             path + ": given twice (each bundle of a row is one training seed)");
        LS_ASSIGN_OR_RETURN(std::shared_ptr<ModelBundle> b, ModelBundle::load(path));
        LS_TRY(applyBundleOverrides(o, *b, path, false));
        const ModelConfig& c = b->config();
        variants.push_back(
            ablationRowFor(c.predictor.noVq, speakerInputName(c.predictor.speakerInput)));
        out.bundles.push_back(std::move(b));
    }
    const AblationRow full = ablationRowFor(false, "cross_attention");
    auto rowIndex = [&](const std::string& label) {
        return size_t(std::find_if(out.rows.begin(), out.rows.end(),
                                   [&](const AblationRow& r) { return r.label == label; }) -
                      out.rows.begin());
    };
    for (const AblationRow& v : variants)
        if (v.label != full.label && rowIndex(v.label) == out.rows.size())
            out.rows.push_back(v);
    out.rows.push_back(full);
    std::vector<int> size(out.rows.size(), 0), named(out.rows.size(), 0);
    size.back() = named.back() = 1;  // Full's first bundle is the --model
    for (const AblationRow& v : variants)
        ++size[out.rowOf.emplace_back(rowIndex(v.label))];
    for (size_t i = 0; i < variants.size(); ++i) {
        const size_t row = out.rowOf[i];
        ++named[row];
        out.methodNames.push_back(size[row] > 1
                                      ? variants[i].label + " bundle " + std::to_string(named[row])
                                      : variants[i].label);
    }
    return out;
}

int runEvalPipeline(const EvalPipelineOptions& o, double* seconds) {
    const auto start = Clock::now();
    auto bundle = ModelBundle::load(o.model);
    if (!bundle.ok())
        return fail(bundle.error().message);
    if (auto s = applyBundleOverrides(o, **bundle, o.model, true); !s.ok())
        return fail(s.error().message);
    std::vector<std::string> names;
    if (o.baselines == "all")
        names = baselineNames();
    else if (o.baselines != "none")
        names = splitCommaList(o.baselines);
    for (const std::string& n : names) {
        const auto known = baselineNames();
        if (std::find(known.begin(), known.end(), n) == known.end())
            return fail("unknown baseline '" + n + "'; known: all, none or a list of nn_motion, " +
                        "nn_audio, random, median, mirror, delayed_mirror, random_expression, " +
                        "random_walk");
    }
    auto loaded = loadAblations(o);
    if (!loaded.ok())
        return fail(loaded.error().message);
    const std::vector<std::shared_ptr<ModelBundle>>& ablations = loaded->bundles;
    auto train = readL2LSplit(o.data, "train");
    if (!train.ok())
        return fail(train.error().message);
    auto test = readL2LSplit(o.data, o.split);
    if (!test.ok())
        return fail(test.error().message);
    auto trainPtr = std::make_shared<const L2LSplit>(std::move(*train));
    auto testPtr = std::make_shared<const L2LSplit>(std::move(*test));
    std::fprintf(stderr,
                 "evaluating %s on %s/%s: %d test sequences of %d frames, %d training "
                 "sequences; %d baselines, %zu ablations, %d samples, %d bootstrap "
                 "resamples\n",
                 (*bundle)->id().c_str(), o.data.c_str(), o.split.c_str(), testPtr->count,
                 testPtr->frames, trainPtr->count, int(names.size()), ablations.size(), o.samples,
                 o.bootstrap);

    CliProgress progress;
    EvalOptions options;
    options.samples = o.samples;
    options.bootstrap = o.bootstrap;
    options.seed = o.seed;
    Json savedPredictions = Json::array();
    if (o.savePredictions)
        options.onPredictions = [&](const std::string& method, int sample,
                                    const std::vector<MotionSequence>& predictions) {
            return savePredictionSplit(o, *testPtr, method, sample, predictions, savedPredictions);
        };
    const auto prepStart = Clock::now();
    auto evaluator = Evaluator::create(trainPtr, testPtr, options, progress);
    if (!evaluator.ok())
        return fail(evaluator.error().message);
    std::vector<std::pair<std::string, double>> timings = {{"preparation", since(prepStart)}};
    WorldOptions world;
    if (std::string error; !worldFromOptions(o.parallel, world, error))
        return fail(error);
    auto job = Job::join(world);
    if (!job.ok()) {
        fail(job.error().message);
        return exitStatusFor(job.error());  // the launcher retries a port in use
    }
    // Scores `method` (on a job: from the predictions its ranks share out); nullopt on the ranks
    // other than 0, which only predict their share.
    auto score = [&](ListenerMethod& method) -> Result<std::optional<MethodScores>> {
        if ((*job)->size() == 1) {
            LS_ASSIGN_OR_RETURN(MethodScores scores, evaluator->evaluate(method, progress));
            return std::optional<MethodScores>(std::move(scores));
        }
        LS_ASSIGN_OR_RETURN(auto shared, shareOut(**job, method, *evaluator, o.samples));
        if (!shared)
            return std::optional<MethodScores>();
        LS_ASSIGN_OR_RETURN(MethodScores scores, evaluator->evaluate(*shared, progress));
        return std::optional<MethodScores>(std::move(scores));
    };

    EvalReport report;
    report.title = "Evaluation of " + (*bundle)->id() + " on " + o.data + " (" + o.split + ")";
    report.groundTruth = evaluator->groundTruth();
    report.trainingLag = evaluator->trainingLag();
    report.trainingTlcc = evaluator->trainingTlcc();
    BaselineContext ctx;
    ctx.train = trainPtr;
    ctx.seed = o.seed;
    ctx.delayFrames = evaluator->trainingLag();
    ctx.model = *bundle;
    for (const std::string& n : names) {
        auto method = makeBaseline(n, ctx);
        if (!method.ok())
            return fail(method.error().message);
        auto scores = score(**method);
        if (!scores.ok())
            return fail(scores.error().message);
        if (!*scores)
            continue;
        timings.push_back({(*scores)->name, (*scores)->seconds});
        report.table1.push_back(std::move(**scores));
    }
    // The planted listener itself, redrawn: what a perfect model of the synthetic policy scores.
    std::string policyPath = o.policyConfig == "none" ? "" : o.policyConfig;
    if (o.policyConfig.empty()) {
        std::error_code ec;
        const fs::path beside = fs::path(o.data) / "synth_config.json";
        if (fs::is_regular_file(beside, ec))
            policyPath = beside.string();
    }
    if (!policyPath.empty()) {
        auto config = loadSynthConfig(policyPath);
        if (!config.ok())
            return fail(config.error().message);
        auto method = makePlantedPolicyMethod(*testPtr, o.data, *config, o.seed);
        if (!method.ok())
            return fail(policyPath + ": " + method.error().message);
        auto scores = score(**method);
        if (!scores.ok())
            return fail(scores.error().message);
        if (*scores) {
            timings.push_back({(*scores)->name, (*scores)->seconds});
            report.table1.push_back(std::move(**scores));
        }
    }
    // Sampling overrides, checked for every bundle before any work.
    auto oursSampling = samplingOverride(o, **bundle, o.model);
    if (!oursSampling.ok())
        return fail(oursSampling.error().message);
    std::vector<std::optional<SamplingParams>> ablationSampling;
    for (size_t i = 0; i < ablations.size(); ++i) {
        auto s = samplingOverride(o, *ablations[i], o.ablations[i]);
        if (!s.ok())
            return fail(s.error().message);
        ablationSampling.push_back(*s);
    }
    if (*oursSampling) {
        const std::string note = samplingNote(**oursSampling, !ablations.empty());
        report.title += "; " + note;
    }
    if (!o.clipEdges.empty())
        report.title += "; " + clipEdgesNote(o, !ablations.empty());
    if (const std::string face = faceSamplingNote(o, **bundle, !ablations.empty()); !face.empty())
        report.title += "; " + face;
    ModelMethod ours(*bundle, "Ours", o.seed, *oursSampling);
    auto oursResult = score(ours);
    if (!oursResult.ok())
        return fail(oursResult.error().message);
    if (!*oursResult) {  // a rank other than 0: its share of the ablations' predictions, then done
        for (size_t i = 0; i < ablations.size(); ++i) {
            ModelMethod method(ablations[i], "ablation", o.seed, ablationSampling[i]);
            if (auto shared = score(method); !shared.ok())
                return fail(o.ablations[i] + ": " + shared.error().message);
        }
        return 0;
    }
    const MethodScores* oursScores = &**oursResult;
    timings.push_back({"Ours", oursScores->seconds});
    for (MethodScores& m : report.table1)
        evaluator->compare(*oursScores, m);
    report.table1.push_back(*oursScores);

    // Table 2: one row per variant, in the order the variants first appear and Full (the --model
    // bundle, then any Full bundles of --ablations) last. A row of several bundles is one variant
    // trained with several seeds; it shows their mean.
    if (!ablations.empty()) {
        std::vector<AblationRow> rows = loaded->rows;
        rows.back().bundles.push_back(o.model);
        rows.back().seeds.push_back(*oursScores);
        for (size_t i = 0; i < ablations.size(); ++i) {
            const std::string& name = loaded->methodNames[i];
            ModelMethod method(ablations[i], name, o.seed, ablationSampling[i]);
            auto scores = score(method);  // in --ablations order, as on the other ranks
            if (!scores.ok())
                return fail(o.ablations[i] + ": " + scores.error().message);
            timings.push_back({"ablation " + name, (*scores)->seconds});
            AblationRow& row = rows[loaded->rowOf[i]];
            row.bundles.push_back(o.ablations[i]);
            row.seeds.push_back(std::move(**scores));
        }
        for (AblationRow& row : rows) {
            if (row.seeds.size() == 1) {
                row.scores = std::move(row.seeds.front());
                row.seeds.clear();
                continue;
            }
            auto mean = meanOverSeeds(row.label, row.seeds, evaluator->options().level);
            if (!mean.ok())
                return fail(mean.error().message);
            row.scores = std::move(*mean);
        }
        for (size_t i = 0; i + 1 < rows.size(); ++i)
            evaluator->compare(rows.back().scores, rows[i].scores);
        report.table2 = std::move(rows);
    }

    Json info = Json::object();
    info["model"] = Json{{"path", o.model}, {"id", (*bundle)->id()}};
    info["data"] = o.data;
    info["split"] = o.split;
    info["test_sequences"] = testPtr->count;
    info["train_sequences"] = trainPtr->count;
    info["frames"] = testPtr->frames;
    info["samples"] = o.samples;
    info["bootstrap"] = o.bootstrap;
    info["seed"] = o.seed;
    info["command"] = invocation();
    Json ab = Json::array();
    for (const std::string& a : o.ablations)
        ab.push_back(a);
    info["ablations"] = ab;
    // The sampling when an option replaced the bundle's, and always for factored codes (with
    // their face sampling).
    if (const Json face = (*bundle)->config().faceSamplingJson();
        *oursSampling || !face.is_null()) {
        const SamplingParams& sp = *oursSampling ? **oursSampling : (*bundle)->config().sampling;
        info["sampling"] =
            Json{{"temperature", sp.temperature}, {"top_p", sp.topP}, {"guidance", sp.guidance}};
        if (!face.is_null())
            info["sampling"].update(face);
    }
    if (!o.clipEdges.empty())
        info["clip_edges"] = o.clipEdges;
    info["policy_config"] = policyPath;
    if (auto synth = readJsonFile((fs::path(o.data) / "synth_config.json").string()); synth.ok())
        info["synthetic_corpus"] = Json{{"simulation", true},
                                        {"seed", synth->value("seed", Json())},
                                        {"config", synth->value("config", Json())}};
    Json t = Json::object();
    for (const auto& [name, s] : timings)
        t[name] = s;
    const double total = since(start);
    t["total"] = total;
    info["seconds"] = t;
    report.info = info;
    if (info.contains("synthetic_corpus"))
        report.title += " - a synthetic corpus: the numbers describe a simulation";
    if (Status st = writeReport(report, o.out); !st.ok())
        return fail(st.error().message);
    if (o.savePredictions) {
        const Json index = {{"format", "ls-eval-predictions"},
                            {"version", 1},
                            {"data", o.data},
                            {"split", o.split},
                            {"layout",
                             "L2L: <folder>/<split>/p0_list_faces_clean_deca.npy (the "
                             "method's listener), p1_speak_{faces,audio,files}_clean_"
                             "deca.npy (the speaker inputs it was given)"},
                            {"predictions", savedPredictions}};
        const std::string path = (fs::path(o.out) / "predictions" / "index.json").string();
        if (Status st = writeJsonFile(path, index); !st.ok())
            return fail(st.error().message);
    }
    if (!o.quiet) {
        std::printf("%s\n", table1Markdown(report).c_str());
        if (!report.table2.empty())
            std::printf("%s\n", table2Markdown(report).c_str());
    }
    std::printf("run time: total %.1f s", total);
    for (const auto& [name, s] : timings)
        std::printf("; %s %.1f s", name.c_str(), s);
    std::printf("\nwrote %s/{table1.md,table1.csv,report.json,tlcc.png,tlcc.svg%s}\n",
                o.out.c_str(), report.table2.empty() ? "" : ",table2.md,table2.csv");
    if (seconds)
        *seconds = total;
    return 0;
}

void addEvaluateCommand(CLI::App& app, int& exitCode) {
    auto o = std::make_shared<EvalPipelineOptions>();
    auto cue = std::make_shared<CueEvalCliOptions>();
    CLI::App* cmd = app.add_subcommand(
        "eval",
        "The paper's evaluation suite (docs/evaluation.md): Table 1 (baselines) and, with "
        "--ablations, Table 2, as Markdown, CSV and JSON with bootstrap 95% intervals and "
        "significance flags, plus TLCC curves as PNG/SVG. With --conversations instead: the "
        "event-locked evaluation per cue (cues.json, cues.md)");
    cmd->alias("evaluate");
    cmd->add_option("-m,--model", o->model,
                    "Model bundle (the 'Ours' row); required for Table 1, optional with "
                    "--conversations")
        ->check(CLI::ExistingFile);
    cmd->add_option("-d,--data", o->data,
                    "L2L channel folder (train/ and the test split); with --conversations: the "
                    "corpus whose train split fits the baselines (default: found beside them)")
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--conversations", cue->conversations,
                    "Per-cue evaluation: conversation folders (events.json + motion + audio) or "
                    "folders of conv_* subfolders")
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--train-conversations", cue->trainConversations,
                    "Per-cue evaluation: folder of training conversations for the Random "
                    "baseline (default: conversations/train beside --conversations)")
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--policy-config", o->policyConfig,
                    "Synth config whose listener policy is redrawn for the 'Planted policy' "
                    "reference row (another take of the planted listener: what a perfect model "
                    "of it scores); default: the corpus' synth_config.json when there is one; "
                    "'none': no such row");
    cmd->add_option("--random-moments", cue->randomMoments,
                    "Per-cue evaluation: random moments per conversation and row")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
    cmd->add_option("--window", cue->windowFrames,
                    "Per-cue evaluation: response window in frames (also the random moments' "
                    "distance from cues)")
        ->capture_default_str()
        ->check(CLI::Range(10, 600));
    cmd->add_option("--temperature", o->temperature,
                    "The model's sampling temperature, for Ours and the ablations (default: "
                    "each bundle's)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--top-p", o->topP, "The model's nucleus top-p (default: each bundle's)")
        ->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--guidance", o->guidance,
                    "The model's classifier-free guidance scale (default: each bundle's)")
        ->check(CLI::Range(0.0, 10.0));
    cmd->add_option("--face-temperature-scale", o->faceTemperatureScale,
                    "Factored codes: the face codes' temperature as a multiple of the window's "
                    "(default: each bundle's sampling.face_temperature_scale)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--face-guidance-scale", o->faceGuidanceScale,
                    "Factored codes: the share of the guidance the face codes get, 0 (unguided) "
                    "to 4 (default: each bundle's sampling.face_guidance_scale)")
        ->check(CLI::Range(0.0, 4.0));
    cmd->add_option(
           "--clip-edges", o->clipEdges,
           "What the model sees beyond a clip's edges, for Ours and the ablations: held "
           "(a listener at rest, the speaker's first and last frames) or mean (the "
           "training mean, no past: sessions 1-22); default: each bundle's (docs/model.md, "
           "\"Clip edges\")")
        ->check(CLI::IsMember({"held", "mean"}));
    cmd->add_option("--split", o->split, "Split to evaluate on")->capture_default_str();
    cmd->add_flag("--save-predictions", o->savePredictions,
                  "Also write every method's outputs (each sample) as L2L splits beside the "
                  "speaker arrays they were paired with, under <out>/predictions/ (index.json "
                  "lists them)");
    cmd->add_option("--baselines", o->baselines,
                    "all, none, or a comma-separated list of: nn_motion, nn_audio, random, "
                    "median, mirror, delayed_mirror, random_expression, random_walk")
        ->capture_default_str();
    cmd->add_option("--ablations", o->ablations,
                    "Bundles trained with the Table 2 variants (NoVQ, a, m, a+m; more Full "
                    "ones beside --model): several bundles of one variant are its training "
                    "seeds, and its row shows their mean and spread")
        ->check(CLI::ExistingFile);
    cmd->add_option("-n,--samples", o->samples, "Samples per input for stochastic methods")
        ->capture_default_str()
        ->check(CLI::Range(1, 50));
    cmd->add_option("--bootstrap", o->bootstrap, "Bootstrap resamples (0: no intervals)")
        ->capture_default_str()
        ->check(CLI::Range(0, 100000));
    cmd->add_option("-s,--seed", o->seed, "Seed (sampling, random baselines, bootstrap)")
        ->capture_default_str();
    cmd->add_option("-o,--out", o->out, "Report folder (created)")->required();
    cmd->add_flag("-q,--quiet", o->quiet, "Do not print the tables");
    addParallelOptions(cmd, o->parallel,
                       "the test sequences (Table 1) or the conversations (--conversations)");
    cmd->callback([o, cue, &exitCode]() {
        if (o->parallel.nproc > 1) {
            LocalJob job;
            job.ranks = o->parallel.nproc;
            job.threadsPerRank =
                std::max(1, int(std::thread::hardware_concurrency()) / o->parallel.nproc);
            job.threadsOption = false;
            job.timeoutSeconds = o->parallel.timeout;
            job.bindCpus = o->parallel.bindCpus;
            job.arguments = withoutOptions(arguments(), {"--nproc", "--timeout"});
            exitCode = runLocalJob(job, "eval");
            return;
        }
        if (!cue->conversations.empty()) {
            exitCode = runCueEval(*o, *cue);
            return;
        }
        if (o->model.empty() || o->data.empty()) {
            std::fprintf(stderr,
                         "listener-cli eval: --model and --data are required (or "
                         "--conversations for the per-cue evaluation)\n");
            exitCode = 2;
            return;
        }
        exitCode = runEvalPipeline(*o);
    });
}

}  // namespace ls::cli
