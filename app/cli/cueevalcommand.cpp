// listener-cli eval --conversations: the event-locked (per cue) evaluation over whole
// conversations with planted event logs.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>

#include "app/cli/cliprogress.h"
#include "app/cli/commands.h"
#include "app/cli/evalpipeline.h"
#include "core/eval/baselines.h"
#include "core/eval/cueconversation.h"
#include "core/eval/cuemethods.h"
#include "core/eval/cuereport.h"
#include "core/face/facemeasures.h"
#include "core/face/proxyhead.h"
#include "core/media/audiodecoder.h"
#include "core/metrics/synchrony.h"
#include "core/model/job.h"
#include "core/model/modelbundle.h"
#include "core/synth/synthconfig.h"

namespace fs = std::filesystem;

namespace ls::cli {

namespace {

using Clock = std::chrono::steady_clock;

// The planted mean response time of the synthetic listener (docs/synthetic.md), the Delayed
// Mirror's delay when no training split is at hand to fit it.
constexpr int kFallbackMirrorDelay = 17;

int fail(const std::string& message) {
    std::fprintf(stderr, "listener-cli eval: %s\n", message.c_str());
    return 1;
}

bool isSplitName(const std::string& n) {
    return n == "test" || n == "val" || n == "validation";
}

// <corpus>/conversations/<split>[/conv_NNN] -> <corpus>/conversations/train, if it exists.
std::string trainConversationsBeside(const std::string& path) {
    fs::path p = fs::path(path).lexically_normal();
    if (p.filename().empty())
        p = p.parent_path();
    if (p.filename().string().rfind("conv_", 0) == 0)
        p = p.parent_path();
    if (!isSplitName(p.filename().string()))
        return "";
    std::error_code ec;
    const fs::path train = p.parent_path() / "train";
    return fs::is_directory(train, ec) ? train.string() : "";
}

// <corpus>/conversations/<split>[/conv_NNN] -> <corpus>, if it holds an L2L train split.
std::string corpusBeside(const std::string& path) {
    fs::path p = fs::path(path).lexically_normal();
    if (p.filename().empty())
        p = p.parent_path();
    for (int up = 0; up < 3 && !p.empty(); ++up, p = p.parent_path())
        if (p.filename() == "conversations") {
            std::error_code ec;
            const fs::path root = p.parent_path();
            if (fs::is_regular_file(root / "train" / "p0_list_faces_clean_deca.npy", ec))
                return root.string();
            return "";
        }
    return "";
}

// The synth config that planted the conversations at `path`: a synth_config.json in the folder
// itself (`synth --speech`), else <corpus>/synth_config.json for
// <corpus>/conversations/<split>[/conv_NNN]; "" when there is none.
std::string synthConfigBeside(const std::string& path) {
    fs::path p = fs::path(path).lexically_normal();
    if (p.filename().empty())
        p = p.parent_path();
    if (std::error_code ec; fs::is_regular_file(p / "synth_config.json", ec))
        return (p / "synth_config.json").string();
    for (int up = 0; up < 3 && !p.empty(); ++up, p = p.parent_path())
        if (p.filename() == "conversations") {
            std::error_code ec;
            const fs::path config = p.parent_path() / "synth_config.json";
            return fs::is_regular_file(config, ec) ? config.string() : "";
        }
    return "";
}

// One method's motion for one conversation and sample, as the ranks exchange it.
struct SharedMotion {
    int32_t method = 0, conversation = 0, sample = 0;
    MotionSequence motion;
};

void appendMotion(std::string& blob, const SharedMotion& m) {
    const int32_t head[4] = {m.method, m.conversation, m.sample, int32_t(m.motion.frames())};
    blob.append(reinterpret_cast<const char*>(head), sizeof(head));
    const double fps = m.motion.fps();
    blob.append(reinterpret_cast<const char*>(&fps), sizeof(fps));
    blob.append(reinterpret_cast<const char*>(m.motion.data().data()),
                size_t(m.motion.data().size()) * sizeof(float));
}

std::vector<SharedMotion> parseMotions(const std::string& blob) {
    std::vector<SharedMotion> out;
    size_t at = 0;
    while (at + 4 * sizeof(int32_t) + sizeof(double) <= blob.size()) {
        int32_t head[4];
        double fps = 0;
        std::memcpy(head, blob.data() + at, sizeof(head));
        std::memcpy(&fps, blob.data() + at + sizeof(head), sizeof(fps));
        at += sizeof(head) + sizeof(fps);
        const size_t bytes = size_t(head[3]) * kMotionDims * sizeof(float);
        if (head[3] < 0 || at + bytes > blob.size())
            break;
        MotionMatrix data(head[3], kMotionDims);
        std::memcpy(data.data(), blob.data() + at, bytes);
        at += bytes;
        out.push_back({head[0], head[1], head[2], MotionSequence(std::move(data), fps)});
    }
    return out;
}

// With several ranks: each computes every method's motion for its own conversations (i mod N);
// rank 0 gets them all and the methods read them from there, so its report is the one process
// would write. Returns false on the other ranks (nothing more to do) or on a failure (`code`).
bool shareOutConversations(Job& job, std::vector<CueMethod>& methods, size_t conversations,
                           int& code) {
    std::string blob, failure;
    for (size_t m = 0; m < methods.size() && failure.empty(); ++m)
        for (size_t c = 0; c < conversations && failure.empty(); ++c) {
            if (!job.owns(c))
                continue;
            for (int s = 0; s < methods[m].samples; ++s) {
                auto motion = methods[m].listener(int(c), s);
                if (!motion.ok()) {
                    failure = methods[m].name + ": " + motion.error().message;
                    break;
                }
                appendMotion(blob, {int32_t(m), int32_t(c), int32_t(s), std::move(*motion)});
            }
        }
    auto gathered = job.allGather(failure.empty() ? "M" + blob : "E" + failure,
                                  "gathering the ranks' listener motion");
    if (!gathered.ok()) {
        code = fail(gathered.error().message);
        return false;
    }
    int failed = 0;
    for (size_t r = 0; r < gathered->size(); ++r)
        if ((*gathered)[r].empty() || (*gathered)[r][0] != 'M') {
            ++failed;
            if (job.rank() == 0)
                std::fprintf(stderr, "listener-cli eval: rank %zu: %s\n", r,
                             (*gathered)[r].c_str() + 1);
        }
    code = failed > 0 ? 1 : 0;
    if (failed > 0 || job.rank() != 0)
        return false;
    auto cache = std::make_shared<std::map<std::array<int32_t, 3>, MotionSequence>>();
    for (const std::string& part : *gathered)
        for (SharedMotion& m : parseMotions(part.substr(1)))
            (*cache)[{m.method, m.conversation, m.sample}] = std::move(m.motion);
    for (size_t m = 0; m < methods.size(); ++m)
        methods[m].listener = [cache, m, name = methods[m].name](int c,
                                                                 int s) -> Result<MotionSequence> {
            auto it = cache->find({int32_t(m), int32_t(c), int32_t(s)});
            if (it == cache->end())
                return makeError(ErrorCode::Internal, name + ": no motion for conversation " +
                                                          std::to_string(c) + " from its rank");
            return it->second;
        };
    return true;
}

}  // namespace

int runCueEval(const EvalPipelineOptions& o, const CueEvalCliOptions& cue) {
    const auto start = Clock::now();
    CliProgress progress;
    std::shared_ptr<ModelBundle> bundle;
    if (!o.model.empty()) {
        auto b = ModelBundle::load(o.model);
        if (!b.ok())
            return fail(b.error().message);
        bundle = *b;
        if (auto s = applyBundleOverrides(o, *bundle, o.model, true); !s.ok())
            return fail(s.error().message);
    }
    if (!o.ablations.empty() && !bundle)
        return fail("--ablations needs --model (the Full row)");
    if ((o.faceTemperatureScale >= 0 || o.faceGuidanceScale >= 0) && !bundle)
        return fail(
            "--face-temperature-scale / --face-guidance-scale need --model (a model with "
            "factored codes)");
    auto loaded = loadAblations(o);
    if (!loaded.ok())
        return fail(loaded.error().message);
    const Ablations& ablations = *loaded;

    // Baselines asked for.
    const std::vector<std::string> known = {"random",
                                            "median",
                                            "mirror",
                                            "delayed_mirror",
                                            "nn_motion",
                                            "nn_audio",
                                            "random_expression",
                                            "random_walk"};
    const bool all = o.baselines == "all";
    std::vector<std::string> names;
    if (all)
        names = known;
    else if (o.baselines != "none")
        names = splitCommaList(o.baselines);
    for (const std::string& n : names)
        if (std::find(known.begin(), known.end(), n) == known.end())
            return fail("unknown baseline '" + n + "'; known: all, none or a list of " +
                        "random, median, mirror, delayed_mirror, nn_motion, nn_audio, " +
                        "random_expression, random_walk");
    auto wants = [&](const std::string& n) {
        return std::find(names.begin(), names.end(), n) != names.end();
    };

    // Conversations.
    auto folders = findConversationFolders(cue.conversations);
    if (!folders.ok())
        return fail(folders.error().message);
    const bool needAudio = bundle || wants("nn_audio") || wants("random_walk");
    auto convs = std::make_shared<std::vector<CueConversation>>();
    bool simulation = false;
    for (size_t i = 0; i < folders->size(); ++i) {
        const std::string& f = (*folders)[i];
        progress.update(int64_t(i), int64_t(folders->size()), "reading conversations");
        auto c = readCueConversation(f, false);
        if (!c.ok())
            return fail(c.error().message);
        if (needAudio && c->speakerAudio.samples.empty()) {
            if (c->audioPath.empty())
                return fail(f + ": no speaker audio (speaker.wav or speaker.mp4) for the model");
            auto audio = decodeAudio(c->audioPath, kModelSampleRate, progress);
            if (!audio.ok())
                return fail(audio.error().message);
            c->speakerAudio = std::move(*audio);
        }
        simulation = simulation || c->simulation;
        convs->push_back(std::move(*c));
    }
    std::vector<std::string> notes;

    // Training data for the baselines: the L2L train split and the training conversations.
    std::string corpus = o.data.empty() ? corpusBeside(cue.conversations.front()) : o.data;
    std::shared_ptr<const L2LSplit> train;
    const bool needTrainSplit = std::any_of(names.begin(), names.end(), [](const std::string& n) {
        return n != "mirror" && n != "random";
    });
    if (!corpus.empty() && needTrainSplit) {
        auto t = readL2LSplit(corpus, "train");
        if (!t.ok())
            return fail(t.error().message);
        train = std::make_shared<const L2LSplit>(std::move(*t));
    }
    std::string trainConvFolder = cue.trainConversations.empty()
                                      ? trainConversationsBeside(cue.conversations.front())
                                      : cue.trainConversations;
    auto pool = std::make_shared<std::vector<MotionSequence>>();
    if (wants("random") && !trainConvFolder.empty()) {
        auto tf = findConversationFolders({trainConvFolder});
        if (!tf.ok())
            return fail(tf.error().message);
        for (const std::string& f : *tf) {
            auto c = readCueConversation(f, false);
            if (!c.ok())
                return fail(c.error().message);
            pool->push_back(std::move(c->listener));
        }
    }

    std::fprintf(stderr,
                 "per-cue evaluation of %s on %zu conversations; %d samples, %d bootstrap "
                 "resamples\n",
                 bundle ? bundle->id().c_str() : "(no model)", convs->size(), o.samples,
                 o.bootstrap);

    // Methods: the baselines, then the model.
    CueMels mels;
    if (needAudio) {
        auto m = conversationMels(*convs, bundle ? bundle->config().audio : MelConfig{}, progress);
        if (!m.ok())
            return fail(m.error().message);
        mels = *m;
    }
    BaselineContext ctx;
    ctx.train = train;
    ctx.seed = o.seed;
    ctx.model = bundle;
    ctx.delayFrames = kFallbackMirrorDelay;
    std::string delaySource = "fallback: the planted mean lag of docs/synthetic.md";
    if (train && wants("delayed_mirror")) {
        auto head = std::make_shared<ProxyHead>();
        auto curve = trainingSynchronyTlcc(
            *train, [head](const MotionSequence& m) { return lipCurvatureSeries(*head, m); }, 60,
            progress);
        if (!curve.ok())
            return fail(curve.error().message);
        ctx.delayFrames = std::max(0, peakLag(*curve));
        delaySource = "peak of the training split's lip-curvature TLCC (" + corpus + "/train)";
    }
    std::vector<CueMethod> methods;
    std::vector<std::string> used;
    for (const std::string& n : names) {
        if (n == "random") {
            methods.push_back(randomCueMethod(convs, pool, o.seed, o.samples));
            used.push_back(n);
            if (!pool->empty())
                notes.push_back("Random: the listener of a random training conversation of " +
                                trainConvFolder + " (cut or looped to length)");
            else if (convs->size() > 1)
                notes.push_back(
                    "Random: the GT listener of another evaluated conversation (cut "
                    "or looped to length)");
            else
                notes.push_back(
                    "Random: the conversation's own GT listener, circularly shifted "
                    "by a seeded 1/4 to 3/4 of its length");
            continue;
        }
        const bool needsTrain = n != "mirror" && n != "delayed_mirror";
        const bool needsModel = n == "random_walk";
        if ((needsTrain && !train) || (needsModel && !bundle)) {
            const std::string why =
                needsModel && !bundle ? "needs --model" : "needs an L2L train split (--data)";
            if (!all)
                return fail("baseline " + n + " " + why);
            notes.push_back(baselineLabel(n) + ": left out (" + why + ")");
            continue;
        }
        auto m = baselineCueMethod(n, ctx, convs, mels, o.samples);
        if (!m.ok())
            return fail(m.error().message);
        methods.push_back(std::move(*m));
        used.push_back(n);
        if (n == "nn_motion" || n == "nn_audio")
            notes.push_back(baselineLabel(n) +
                            ": the Table-1 baseline on 64-frame windows every "
                            "32 frames, cross-faded");
        if (n == "delayed_mirror")
            notes.push_back("Delayed Mirror: delay " + std::to_string(ctx.delayFrames) +
                            " frames (" + delaySource + ")");
    }
    if (bundle) {
        auto sampling = samplingOverride(o, *bundle, o.model);
        if (!sampling.ok())
            return fail(sampling.error().message);
        if (*sampling)
            notes.push_back(samplingNote(**sampling, !ablations.bundles.empty()));
        if (!o.clipEdges.empty())
            notes.push_back(clipEdgesNote(o, !ablations.bundles.empty()));
        if (const std::string face = faceSamplingNote(o, *bundle, !ablations.bundles.empty());
            !face.empty())
            notes.push_back(face);
        methods.push_back(
            modelCueMethod(bundle, convs, mels, "Ours", o.seed, o.samples, *sampling));
        // Table 2's variants per cue: each bundle a method of its own (docs/evaluation.md).
        for (size_t i = 0; i < ablations.bundles.size(); ++i) {
            const std::shared_ptr<ModelBundle>& ab = ablations.bundles[i];
            auto abSampling = samplingOverride(o, *ab, o.ablations[i]);
            if (!abSampling.ok())
                return fail(abSampling.error().message);
            CueMels abMels = mels;
            if (ab->config().audio.toJson() != bundle->config().audio.toJson()) {
                auto m = conversationMels(*convs, ab->config().audio, progress);
                if (!m.ok())
                    return fail(o.ablations[i] + ": " + m.error().message);
                abMels = *m;
            }
            methods.push_back(modelCueMethod(ab, convs, abMels, ablations.methodNames[i], o.seed,
                                             o.samples, *abSampling));
        }
        if (!bundle->config().predictor.noVq) {
            methods.push_back(roundTripCueMethod(bundle, convs));
            notes.push_back(
                "VQ round trip: the GT listener through the model's codebook and "
                "decoder (the ceiling of Ours)");
        }
    }

    // The planted listener itself, redrawn: what a perfect model of the policy scores.
    const std::string policyPath = o.policyConfig.empty()
                                       ? synthConfigBeside(cue.conversations.front())
                                       : (o.policyConfig == "none" ? "" : o.policyConfig);
    if (!policyPath.empty()) {
        auto config = loadSynthConfig(policyPath);
        if (!config.ok())
            return fail(config.error().message);
        auto policy = plantedPolicyCueMethod(
            convs, std::make_shared<const SynthConfig>(std::move(*config)), o.seed, o.samples);
        if (!policy.ok())
            return fail(policyPath + ": " + policy.error().message +
                        " (--policy-config names the config that planted the conversations; "
                        "'none' drops the Planted policy row)");
        methods.push_back(std::move(*policy));
        notes.push_back(
            "Planted policy: the synthetic listener redrawn over the same cues with "
            "the policy of " +
            policyPath +
            " (another take of the GT's own stochastic policy: what a perfect model "
            "of it scores)");
    }

    WorldOptions world;
    if (std::string error; !worldFromOptions(o.parallel, world, error))
        return fail(error);
    if (world.size > 1) {
        auto job = Job::join(world);
        if (!job.ok()) {
            fail(job.error().message);
            return exitStatusFor(job.error());  // the launcher retries a port in use
        }
        int code = 0;
        if (!shareOutConversations(**job, methods, convs->size(), code))
            return code;
    }

    CueResponseOptions options;
    options.windowFrames = cue.windowFrames;
    options.separationFrames = cue.windowFrames;
    options.randomMoments = cue.randomMoments;
    options.bootstrap = o.bootstrap;
    options.seed = o.seed;
    auto report = evaluateCueResponses(*convs, methods, options, progress);
    if (!report.ok())
        return fail(report.error().message);
    if (!ablations.bundles.empty()) {  // Table 2's rows, Full (Ours first) last
        for (const AblationRow& row : ablations.rows)
            report->variants.push_back({row.label, {}});
        report->variants.back().methods.push_back("Ours");
        for (size_t i = 0; i < ablations.bundles.size(); ++i)
            report->variants[ablations.rowOf[i]].methods.push_back(ablations.methodNames[i]);
    }

    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    Json info = Json::object();
    info["command"] = invocation();
    info["model"] = bundle ? Json{{"path", o.model}, {"id", bundle->id()}} : Json();
    info["conversation_folders"] = *folders;
    info["samples"] = o.samples;
    info["bootstrap"] = o.bootstrap;
    info["seed"] = o.seed;
    info["baselines"] = used;
    info["ablations"] = o.ablations;
    info["delayed_mirror_frames"] = ctx.delayFrames;
    info["train_split"] = train ? corpus + "/train" : "";
    info["train_conversations"] = pool->empty() ? "" : trainConvFolder;
    info["simulation"] = simulation;
    info["policy_config"] = policyPath;
    info["notes"] = notes;
    info["seconds"] = seconds;
    std::string title = "Event-locked evaluation (per cue)";
    if (bundle)
        title += " of " + bundle->id();
    std::string noteText;
    if (simulation)
        noteText +=
            "A synthetic corpus: the event logs are planted by a simulation "
            "(docs/synthetic.md), so these numbers describe the simulation.\n";
    for (const std::string& n : notes)
        noteText += "- " + n + "\n";
    if (Status st = writeCueReport(*report, o.out, title, noteText, info); !st.ok())
        return fail(st.error().message);
    if (!o.quiet)
        std::printf("%s\n", cueReportMarkdown(*report, title, noteText).c_str());
    std::printf("run time: total %.1f s\nwrote %s/{cues.json,cues.md}\n", seconds, o.out.c_str());
    return 0;
}

}  // namespace ls::cli
