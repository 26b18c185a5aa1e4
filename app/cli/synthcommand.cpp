#include <algorithm>
#include <cctype>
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
    std::vector<std::string> recordings;
    double recordingShare = 0.25;
};

bool isAudioFile(const std::filesystem::path& p) {
    std::string ext = p.extension().string();
    for (char& c : ext)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    for (const char* e : {".wav", ".flac", ".mp3", ".ogg", ".opus", ".m4a", ".aac", ".mp4", ".mkv",
                          ".webm", ".mov"})
        if (ext == e)
            return true;
    return false;
}

// The recordings named by --recordings (files, or folders whose audio files are taken in name
// order), decoded at the corpus' sample rate.
Result<CorpusRecordings> loadRecordings(const SynthOptions& o, const SynthConfig& config) {
    namespace fs = std::filesystem;
    std::vector<std::string> files;
    for (const std::string& path : o.recordings) {
        std::error_code ec;
        if (!fs::is_directory(path, ec)) {
            files.push_back(path);
            continue;
        }
        std::vector<std::string> inFolder;
        for (const auto& entry : fs::directory_iterator(path, ec))
            if (entry.is_regular_file(ec) && isAudioFile(entry.path()))
                inFolder.push_back(entry.path().string());
        if (inFolder.empty())
            return makeError(ErrorCode::InvalidArgument,
                             path + ": the folder holds no audio files (.wav, .flac, .mp3, ...)");
        std::sort(inFolder.begin(), inFolder.end());
        files.insert(files.end(), inFolder.begin(), inFolder.end());
    }
    CorpusRecordings r;
    r.share = o.recordingShare;
    CliProgress progress;
    for (const std::string& file : files) {
        auto audio = decodeAudio(file, config.sampleRate, progress);
        if (!audio.ok())
            return audio.error();
        r.names.push_back(fs::path(file).filename().string());
        r.audio.push_back(std::move(*audio));
    }
    return r;
}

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
    CorpusRecordings recordings;
    if (!o.recordings.empty()) {
        auto loaded = loadRecordings(o, config);
        if (!loaded.ok()) {
            std::fprintf(stderr, "listener-cli synth: %s\n", loaded.error().message.c_str());
            return 1;
        }
        recordings = std::move(*loaded);
    }
    CliProgress progress;
    auto status = writeCorpus(config, seed, o.out, progress, recordings);
    if (!status.ok()) {
        std::fprintf(stderr, "listener-cli synth: %s\n", status.error().message.c_str());
        return status.error().code == ErrorCode::Cancelled ? 130 : 1;
    }
    std::printf(
        "wrote synthetic corpus (seed %llu, %d train + %d test conversations of %.0f s) to %s\n",
        (unsigned long long)seed, config.trainConversations, config.testConversations,
        config.conversationSeconds, o.out.c_str());
    if (!recordings.audio.empty()) {
        int spoken = 0;
        for (int i = 0; i < config.trainConversations; ++i)
            spoken += recordings.recordingFor(i) >= 0;
        std::printf("%d of the train conversations are spoken by the %zu recordings\n", spoken,
                    recordings.audio.size());
    }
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
    CLI::Option* recordings =
        cmd->add_option("--recordings", options->recordings,
                        "Recordings (audio or media files, or folders of them) that speak for "
                        "a share of the train conversations instead of the synthetic voice, "
                        "e.g. the output of scripts/make-speech (docs/synthetic.md, "
                        "\"Recorded speech\")")
            ->check(CLI::ExistingPath);
    cmd->add_option("--recording-share", options->recordingShare,
                    "Share of the train conversations spoken by --recordings (default 0.25)")
        ->check(CLI::Range(0.0, 1.0))
        ->needs(recordings);
    recordings->excludes("--speech");
    cmd->add_flag("--force", options->force, "Write into a non-empty output folder");
    cmd->add_flag("--print-config", options->printConfig,
                  "Print the effective config as JSON and exit");
    cmd->callback([options, seed, &exitCode]() {
        options->seedGiven = seed->count() > 0;
        exitCode = runSynth(*options);
    });
}

}  // namespace ls::cli
