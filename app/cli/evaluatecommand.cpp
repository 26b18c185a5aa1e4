#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/cli/commands.h"
#include "core/audio/audiobuffer.h"
#include "core/audio/melspectrogram.h"
#include "core/base/json.h"
#include "core/base/rng.h"
#include "core/metrics/synchrony.h"
#include "core/model/generator.h"
#include "core/motion/flamejson.h"

namespace fs = std::filesystem;

namespace ls::cli {

namespace {

constexpr int kSmile = 1;    // the synthetic corpus's smile component (docs/synthetic.md)
constexpr int kMaxLag = 60;  // frames, as the paper's TLCC

std::vector<double> column(const MotionSequence& m, int c) {
    std::vector<double> v(size_t(m.frames()));
    for (int t = 0; t < m.frames(); ++t)
        v[size_t(t)] = m.data()(t, c);
    return v;
}

std::vector<float> expression(const MotionSequence& m) {
    std::vector<float> v;
    v.reserve(size_t(m.frames()) * kExpressionDims);
    for (int t = 0; t < m.frames(); ++t)
        for (int c = 0; c < kExpressionDims; ++c)
            v.push_back(m.data()(t, c));
    return v;
}

// |d pitch / dt|: how much the head nods at each frame.
std::vector<double> nodEnergy(const MotionSequence& m) {
    const std::vector<double> pitch = m.pitchSeries();
    std::vector<double> v(pitch.size(), 0.0);
    for (size_t t = 1; t < pitch.size(); ++t)
        v[t] = std::fabs(pitch[t] - pitch[t - 1]);
    return v;
}

void addCurve(std::vector<double>& sum, const std::vector<double>& curve) {
    if (sum.size() < curve.size())
        sum.resize(curve.size(), 0.0);
    for (size_t i = 0; i < curve.size(); ++i)
        sum[i] += curve[i];
}

int runEvaluate(const std::string& modelPath, const std::string& dir, uint64_t seed, int samples) {
    auto bundle = ModelBundle::load(modelPath);
    if (!bundle.ok()) {
        std::fprintf(stderr, "listener-cli evaluate: %s\n", bundle.error().message.c_str());
        return 1;
    }
    std::vector<fs::path> conversations;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file() && e.path().filename() == "speaker.wav")
            conversations.push_back(e.path().parent_path());
    std::sort(conversations.begin(), conversations.end());
    if (conversations.empty()) {
        std::fprintf(
            stderr,
            "listener-cli evaluate: %s: no conversations (folders with speaker.wav) found\n",
            dir.c_str());
        return 1;
    }
    const MelSpectrogram mel((*bundle)->config().audio);
    const Eigen::VectorXf mean = (*bundle)->listenerStats().mean;
    double l2Model = 0, l2Mean = 0, plantedLag = 0;
    int runs = 0, lagEvents = 0;
    std::vector<double> gtCurve, genCurve, gtNod, genNod;
    for (const fs::path& conv : conversations) {
        auto audio = readWav((conv / "speaker.wav").string());
        auto speaker = readMotionFile((conv / "speaker_motion.npy").string());
        auto listener = readMotionFile((conv / "listener_motion.npy").string());
        if (!audio.ok() || !speaker.ok() || !listener.ok()) {
            std::fprintf(stderr, "listener-cli evaluate: %s: %s\n", conv.c_str(),
                         (!audio.ok()     ? audio.error()
                          : !speaker.ok() ? speaker.error()
                                          : listener.error())
                             .message.c_str());
            return 1;
        }
        const int frames = listener->frames();
        // The speaker's pause onsets as an impulse train: the cues the planted listener answers.
        std::vector<double> cues(size_t(frames), 0.0);
        if (auto events = readJsonFile((conv / "events.json").string());
            events.ok() && events->contains("events"))
            for (const Json& e : (*events)["events"]) {
                if (e.value("type", "") == "pause_onset" && e.value("frame", -1) >= 0 &&
                    e.value("frame", -1) < frames)
                    cues[size_t(e["frame"].get<int>())] = 1.0;
                if (e.value("lag_frames", -1) >= 0) {
                    plantedLag += e["lag_frames"].get<double>();
                    ++lagEvents;
                }
            }
        const Eigen::MatrixXf features = mel.computeForMotion(*audio, frames);
        MotionSequence meanListener(frames);
        for (int t = 0; t < frames; ++t)
            meanListener.data().row(t) = mean.transpose();
        addCurve(gtCurve, tlcc(column(*speaker, kSmile), column(*listener, kSmile), kMaxLag));
        addCurve(gtNod, tlcc(cues, nodEnergy(*listener), kMaxLag));
        for (int s = 0; s < samples; ++s) {
            auto g =
                Generator::create(*bundle, features, &*speaker, mixSeed(seed, uint64_t(s + 1)));
            if (!g.ok() || !g->generate().ok()) {
                std::fprintf(stderr, "listener-cli evaluate: %s: %s\n", conv.c_str(),
                             g.ok() ? "generation failed" : g.error().message.c_str());
                return 1;
            }
            const MotionSequence& out = g->motion();
            l2Model += meanL2(expression(out), expression(*listener), kExpressionDims);
            l2Mean += meanL2(expression(meanListener), expression(*listener), kExpressionDims);
            addCurve(genCurve, tlcc(column(*speaker, kSmile), column(out, kSmile), kMaxLag));
            addCurve(genNod, tlcc(cues, nodEnergy(out), kMaxLag));
            ++runs;
        }
    }
    std::printf("evaluated %s on %zu conversations x %d samples (%s)\n", (*bundle)->id().c_str(),
                conversations.size(), samples, dir.c_str());
    std::printf("  expression L2 per frame: model %.4f, mean-listener baseline %.4f\n",
                l2Model / runs, l2Mean / runs);
    const int gtPeak = peakLag(gtCurve), genPeak = peakLag(genCurve);
    if (gtPeak < 0 || genPeak < 0 || peakLag(gtNod) < 0 || peakLag(genNod) < 0) {
        std::fprintf(stderr, "listener-cli evaluate: %s: conversations too short for a TLCC\n",
                     dir.c_str());
        return 1;
    }
    std::printf(
        "  smile TLCC (speaker -> listener, lags 0..%d): ground truth peak at %d frames (r %.3f), "
        "generated peak at %d frames (r %.3f)\n",
        kMaxLag, gtPeak, gtCurve[size_t(gtPeak)] / double(conversations.size()), genPeak,
        genCurve[size_t(genPeak)] / double(runs));
    const int gtNodPeak = peakLag(gtNod), genNodPeak = peakLag(genNod);
    std::printf(
        "  nod TLCC (speaker pause onsets -> listener |pitch velocity|): ground truth peak at %d "
        "frames "
        "(r %.3f), generated peak at %d frames (r %.3f)\n",
        gtNodPeak, gtNod[size_t(gtNodPeak)] / double(conversations.size()), genNodPeak,
        genNod[size_t(genNodPeak)] / double(runs));
    if (lagEvents)
        std::printf("  planted response lag: mean %.2f frames over %d responses\n",
                    plantedLag / lagEvents, lagEvents);
    return 0;
}

}  // namespace

void addEvaluateCommand(CLI::App& app, int& exitCode) {
    struct Options {
        std::string model, dir;
        uint64_t seed = 1;
        int samples = 1;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand(
        "evaluate",
        "Quick evaluation of a model on raw synthetic conversations: expression L2 and smile TLCC "
        "peak lag of generated vs ground-truth listeners (the paper's full suite is to come)");
    cmd->add_option("-m,--model", o->model, "Model bundle")->required()->check(CLI::ExistingFile);
    cmd->add_option("-d,--conversations", o->dir,
                    "Folder of conversations (e.g. <corpus>/conversations/test)")
        ->required()
        ->check(CLI::ExistingDirectory);
    cmd->add_option("-s,--seed", o->seed, "Seed")->capture_default_str();
    cmd->add_option("-n,--samples", o->samples, "Samples per conversation")
        ->capture_default_str()
        ->check(CLI::Range(1, 50));
    cmd->callback(
        [o, &exitCode]() { exitCode = runEvaluate(o->model, o->dir, o->seed, o->samples); });
}

}  // namespace ls::cli
