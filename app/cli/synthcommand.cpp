#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/cli/cliprogress.h"
#include "app/cli/commands.h"
#include "core/media/audiodecoder.h"
#include "core/synth/corpus.h"
#include "core/synth/speechanalysis.h"
#include "core/synth/synthconfig.h"

namespace ls::cli {

namespace {

struct SynthOptions {
    std::string out;
    std::string configPath;
    uint64_t seed = 1;
    int train = -1, test = -1;
    double seconds = -1;
    bool force = false;
    bool printConfig = false;
    bool seedGiven = false;
    std::string speech;
};

int runSpeech(const SynthOptions& o, const SynthConfig& config, uint64_t seed) {
    CliProgress progress;
    auto audio = decodeAudio(o.speech, config.sampleRate, progress);
    if (!audio.ok()) {
        std::fprintf(stderr, "listener-cli synth: %s\n", audio.error().message.c_str());
        return 1;
    }
    const SpeechAnalysis analysis = analyseSpeech(*audio);
    if (auto s = writeSpeechConversation(config, *audio, o.speech, seed, o.out); !s.ok()) {
        std::fprintf(stderr, "listener-cli synth: %s\n", s.error().message.c_str());
        return 1;
    }
    int utterances = 0, emphasis = 0;
    for (const auto& seg : analysis.segments)
        utterances += seg.kind == "utterance";
    for (const auto& syl : analysis.syllables)
        emphasis += syl.emphasis;
    std::printf(
        "%s: %.1f s, %d utterances, %zu syllables (%d emphasised), %zu pauses, %zu laughs\n",
        o.speech.c_str(), analysis.duration, utterances, analysis.syllables.size(), emphasis,
        analysis.pauses.size(), analysis.laughs.size());
    std::printf("wrote the speaker and planted listener (seed %llu) to %s\n",
                (unsigned long long)seed, o.out.c_str());
    return 0;
}

int runSynth(const SynthOptions& o) {
    SynthConfig config;
    uint64_t seed = o.seed;
    if (!o.configPath.empty()) {
        // A synth_config.json written by an earlier run carries its seed: rerunning from it
        // reproduces that corpus unless --seed says otherwise.
        uint64_t fileSeed = o.seed;
        auto loaded = loadSynthConfig(o.configPath, &fileSeed);
        if (!loaded.ok()) {
            std::fprintf(stderr, "listener-cli synth: %s\n", loaded.error().message.c_str());
            return 1;
        }
        config = *loaded;
        if (!o.seedGiven)
            seed = fileSeed;
    }
    if (o.train >= 0)
        config.trainConversations = o.train;
    if (o.test >= 0)
        config.testConversations = o.test;
    if (o.seconds > 0)
        config.conversationSeconds = o.seconds;
    if (auto valid = config.validate("options"); !valid.ok()) {
        std::fprintf(stderr, "listener-cli synth: %s\n", valid.error().message.c_str());
        return 2;
    }
    if (o.printConfig) {
        std::printf("%s\n", config.toJson().dump(2).c_str());
        return 0;
    }
    if (o.out.empty()) {
        std::fprintf(stderr, "listener-cli synth: --out is required (or use --print-config)\n");
        return 2;
    }
    std::error_code ec;
    if (std::filesystem::exists(o.out, ec) && !std::filesystem::is_empty(o.out, ec) && !o.force) {
        std::fprintf(stderr,
                     "listener-cli synth: %s: folder exists and is not empty; choose another --out "
                     "or pass --force to overwrite the corpus files in it\n",
                     o.out.c_str());
        return 1;
    }
    if (!o.speech.empty())
        return runSpeech(o, config, seed);
    CliProgress progress;
    auto status = writeCorpus(config, seed, o.out, progress);
    if (!status.ok()) {
        std::fprintf(stderr, "listener-cli synth: %s\n", status.error().message.c_str());
        return status.error().code == ErrorCode::Cancelled ? 130 : 1;
    }
    std::printf(
        "wrote synthetic corpus (seed %llu, %d train + %d test conversations of %.0f s) to %s\n",
        (unsigned long long)seed, config.trainConversations, config.testConversations,
        config.conversationSeconds, o.out.c_str());
    std::printf("describe it with: listener-cli info %s\n", o.out.c_str());
    return 0;
}

}  // namespace

void addSynthCommand(CLI::App& app, int& exitCode) {
    auto options = std::make_shared<SynthOptions>();
    CLI::App* cmd = app.add_subcommand(
        "synth",
        "Generate a synthetic dyadic conversation corpus with a planted listener policy: an L2L "
        "dataset folder (train/, test/), long raw conversations and the event log");
    cmd->add_option("-o,--out", options->out,
                    "Output folder (created; must be empty unless --force)");
    CLI::Option* seed = cmd->add_option(
        "-s,--seed", options->seed,
        "Random seed (default 1, or the seed stored in a --config written by synth); "
        "the same config and seed give identical bytes");
    cmd->add_option("-c,--config", options->configPath,
                    "Synth config JSON (see docs/synthetic.md; --print-config shows the defaults)")
        ->check(CLI::ExistingFile);
    cmd->add_option("--train-conversations", options->train,
                    "Override the number of train conversations")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--test-conversations", options->test,
                    "Override the number of test conversations")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--seconds", options->seconds, "Override the length of each conversation (s)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--speech", options->speech,
                    "A real recording (any media file): write one conversation whose speaker "
                    "is this recording, with utterances, pauses, emphasis and laughs derived "
                    "from its energy and pitch, instead of a synthetic corpus")
        ->check(CLI::ExistingFile);
    cmd->add_flag("--force", options->force, "Write into a non-empty output folder");
    cmd->add_flag("--print-config", options->printConfig,
                  "Print the effective config as JSON and exit");
    cmd->callback([options, seed, &exitCode]() {
        options->seedGiven = seed->count() > 0;
        exitCode = runSynth(*options);
    });
}

}  // namespace ls::cli
