#include "core/synth/corpus.h"
#include "core/synth/speechanalysis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <vector>

#include "core/audio/melspectrogram.h"
#include "core/base/fileio.h"
#include "core/base/npyarray.h"
#include "core/base/rng.h"
#include "core/motion/flamejson.h"
#include "core/motion/l2ldataset.h"

namespace fs = std::filesystem;

namespace ls {

namespace {

constexpr uint64_t kTestSeedOffset = 1000000;

struct ConversationRecord {
    std::string id;
    std::string split;
    int index = 0;
    uint64_t seed = 0;
    int frames = 0;
    int firstWindow = 0;
    int windows = 0;
    std::vector<SynthEvent> events;
};

// Records what this run creates so that a failed or cancelled run removes exactly that:
// directories that did not exist before (with everything in them) and files written into
// directories that did.
class OutputTracker final {
public:
    ~OutputTracker() {
        if (m_committed)
            return;
        std::error_code ec;
        for (auto it = m_files.rbegin(); it != m_files.rend(); ++it)
            fs::remove(*it, ec);
        for (auto it = m_dirs.rbegin(); it != m_dirs.rend(); ++it)
            fs::remove_all(*it, ec);
    }
    Status makeDirectories(const std::string& dir) {
        std::vector<fs::path> missing;
        std::error_code ec;
        for (fs::path p = fs::path(dir); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
            missing.push_back(p);
            if (p == p.parent_path())
                break;
        }
        LS_TRY(ls::makeDirectories(dir));
        for (auto it = missing.rbegin(); it != missing.rend(); ++it)
            if (!insideCreatedDir(*it))
                m_dirs.push_back(*it);
        return {};
    }
    // Call before writing `file`.
    void willWrite(const std::string& file) {
        if (!insideCreatedDir(fs::path(file)))
            m_files.push_back(fs::path(file));
    }
    void commit() { m_committed = true; }

private:
    bool insideCreatedDir(const fs::path& p) const {
        for (const fs::path& d : m_dirs) {
            auto mismatch = std::mismatch(d.begin(), d.end(), p.begin(), p.end());
            if (mismatch.first == d.end())
                return true;
        }
        return false;
    }
    std::vector<fs::path> m_dirs, m_files;
    bool m_committed = false;
};

const char* const kL2LArrays[] = {"p0_list_faces", "p1_speak_faces", "p1_speak_audio",
                                  "p1_speak_files"};

std::string l2lArrayPath(const std::string& outDir, const std::string& split, const char* name) {
    return outDir + "/" + split + "/" + name + "_clean_deca.npy";
}

// Overwriting a folder that holds an earlier synthetic corpus removes that corpus' own files
// first, so no stale conversation or split survives a smaller new one. Other files stay.
void removePreviousCorpus(const std::string& outDir) {
    auto previous = readJsonFile(outDir + "/synth_config.json");
    if (!previous.ok() || !previous->is_object() ||
        previous->value("format", "") != "ls-synth-config")
        return;
    std::error_code ec;
    fs::remove_all(outDir + "/conversations", ec);
    for (const char* split : {"train", "test"}) {
        for (const char* name : kL2LArrays)
            fs::remove(l2lArrayPath(outDir, split, name), ec);
        fs::remove(outDir + "/" + split, ec);  // only if now empty
    }
    fs::remove(outDir + "/events.json", ec);
    fs::remove(outDir + "/synth_config.json", ec);
}

Json segmentsJson(const std::vector<SpeechSegment>& segments) {
    Json out = Json::array();
    for (const SpeechSegment& s : segments)
        out.push_back({{"kind", s.kind}, {"start", s.start}, {"end", s.end}});
    return out;
}

Json eventsJson(const std::vector<SynthEvent>& events) {
    Json out = Json::array();
    for (const SynthEvent& e : events)
        out.push_back(e.toJson());
    return out;
}

std::string provenance(const std::string& id, const std::string& role, uint64_t corpusSeed,
                       uint64_t seed) {
    const Json p = {{"generator", kSynthGenerator}, {"simulation", true},
                    {"conversation", id},           {"role", role},
                    {"corpus_seed", corpusSeed},    {"seed", seed}};
    return p.dump();
}

// The synth_config.json document (loadSynthConfig reads it): the effective config and seed.
Json synthConfigFileJson(const Json& configJson, uint64_t seed) {
    return {{"format", "ls-synth-config"},
            {"version", 1},
            {"generator", kSynthGenerator},
            {"seed", seed},
            {"config", configJson}};
}

Status writeConversationFiles(const Conversation& conv, const std::string& id,
                              const std::string& dir, const SynthConfig& config,
                              uint64_t corpusSeed, OutputTracker& tracker,
                              const std::string& recording = {}) {
    LS_TRY(tracker.makeDirectories(dir));
    const auto motionArray = [](const MotionSequence& m) {
        const float* p = m.data().data();
        return NpyArray::fromFloats({size_t(m.frames()), size_t(kMotionDims)},
                                    std::vector<float>(p, p + m.data().size()));
    };
    const auto path = [&](const char* name) {
        tracker.willWrite(dir + "/" + name);
        return dir + "/" + name;
    };
    LS_TRY(writeWav(path("speaker.wav"), conv.speakerAudio));
    LS_TRY(writeNpy(path("speaker_motion.npy"), motionArray(conv.speaker)));
    LS_TRY(writeNpy(path("listener_motion.npy"), motionArray(conv.listener)));
    LS_TRY(writeFlameJson(path("speaker.json"),
                          {conv.speaker, provenance(id, "speaker", corpusSeed, conv.seed)}));
    LS_TRY(writeFlameJson(path("listener.json"),
                          {conv.listener, provenance(id, "listener", corpusSeed, conv.seed)}));
    Json events = conversationEventsJson(conv, id, config);
    events["corpus_seed"] = corpusSeed;
    if (!recording.empty())
        events["recording"] = recording;
    LS_TRY(writeJsonFile(path("events.json"), events));
    return {};
}

// Appends the conversation's windows to `split`: motion rows [s, s+T), mel rows [4s, 4s+4T).
// `source` is the windows' second `files` string: "synthetic" or the recording's name.
void appendWindows(const Conversation& conv, const Eigen::MatrixXf& mel, const std::string& id,
                   const std::string& source, const SynthConfig& config, L2LSplit& split) {
    const int T = config.windowFrames;
    const int audioRows = T * kAudioPerMotionFrame;
    const int windows = config.windowsIn(conv.listener.frames());
    for (int w = 0; w < windows; ++w) {
        const int start = w * config.windowStride;
        const float* listener = conv.listener.data().data() + size_t(start) * kMotionDims;
        const float* speaker = conv.speaker.data().data() + size_t(start) * kMotionDims;
        split.listener.insert(split.listener.end(), listener, listener + size_t(T) * kMotionDims);
        split.speaker.insert(split.speaker.end(), speaker, speaker + size_t(T) * kMotionDims);
        // Eigen's MatrixXf is column-major; the npy layout is row-major (time, mel).
        for (int r = 0; r < audioRows; ++r)
            for (int c = 0; c < kMelBins; ++c)
                split.audio.push_back(mel(start * kAudioPerMotionFrame + r, c));
        for (int t = 0; t < T; ++t) {
            split.files.push_back(id);
            split.files.push_back(source);
            split.files.push_back(std::to_string(start + t));
        }
        ++split.count;
    }
}

Json summaryJson(const std::vector<ConversationRecord>& records) {
    std::map<std::string, int> cues, responses;
    std::map<std::string, double> lagSum;
    int pauses = 0, laughs = 0;
    for (const ConversationRecord& r : records) {
        for (const SynthEvent& e : r.events) {
            ++cues[e.type];
            pauses += e.type == "pause_onset";
            laughs += e.type == "laugh";
            if (e.response.empty())
                continue;
            ++responses[e.type + ":" + e.response];
            if (e.lagFrames >= 0)
                lagSum[e.response] += e.lagFrames;
        }
    }
    Json cueCounts = Json::object(), responseCounts = Json::object(), meanLag = Json::object();
    for (const auto& [k, v] : cues)
        cueCounts[k] = v;
    double allLags = 0;
    int allResponses = 0;
    for (const auto& [k, v] : responses)
        responseCounts[k] = v;
    for (const auto& [response, sum] : lagSum) {
        int n = 0;
        for (const auto& [k, v] : responses)
            if (k.substr(k.find(':') + 1) == response)
                n += v;
        meanLag[response] = sum / n;
        allLags += sum;
        allResponses += n;
    }
    auto rate = [](int n, int of) { return of > 0 ? double(n) / of : 0.0; };
    auto count = [&](const std::string& k) {
        auto it = responses.find(k);
        return it == responses.end() ? 0 : it->second;
    };
    return {
        {"cue_counts", cueCounts},
        {"response_counts", responseCounts},
        {"mean_lag_frames", meanLag},
        {"mean_lag_frames_all", allResponses > 0 ? allLags / allResponses : 0.0},
        {"nod_rate", rate(count("pause_onset:nod"), pauses)},
        {"alt_rate", rate(count("pause_onset:brow_raise") + count("pause_onset:smile"), pauses)},
        {"mirror_smile_rate", rate(count("laugh:mirror_smile"), laughs)}};
}

// The first `seconds` of `audio` (all of it when shorter).
AudioBuffer leadingSeconds(const AudioBuffer& audio, double seconds) {
    const size_t keep = size_t(std::llround(seconds * audio.sampleRate));
    if (audio.samples.size() <= keep)
        return audio;
    AudioBuffer out;
    out.sampleRate = audio.sampleRate;
    out.samples.assign(audio.samples.begin(), audio.samples.begin() + std::ptrdiff_t(keep));
    return out;
}

Status checkRecordings(const CorpusRecordings& r, const SynthConfig& config) {
    if (!(r.share >= 0 && r.share <= 1))
        return makeError(ErrorCode::Value, "speech recordings: share must lie in [0, 1], got " +
                                               std::to_string(r.share));
    if (r.names.size() != r.audio.size())
        return makeError(ErrorCode::InvalidArgument,
                         "speech recordings: one name per recording expected");
    if (r.share > 0 && r.audio.empty())
        return makeError(ErrorCode::InvalidArgument,
                         "speech recordings: a share above 0 needs at least one recording");
    const double minSeconds = config.windowFrames / config.fps;
    for (size_t i = 0; i < r.audio.size(); ++i) {
        if (r.audio[i].sampleRate <= 0 || r.audio[i].durationSeconds() < minSeconds) {
            char what[64];
            std::snprintf(what, sizeof what, "%.2f s", r.audio[i].durationSeconds());
            return makeError(ErrorCode::Value, r.names[i] + ": the recording lasts " + what +
                                                   ", shorter than one training window (" +
                                                   std::to_string(config.windowFrames) +
                                                   " frames)");
        }
    }
    return {};
}

}  // namespace

int CorpusRecordings::recordingFor(int index) const {
    if (share <= 0 || audio.empty() || index < 0)
        return -1;
    // Conversation i is spoken when floor((i + 1) p) > floor(i p): p of them, evenly spread.
    const auto upTo = [&](int n) { return int(std::floor(n * share + 1e-9)); };
    if (upTo(index + 1) == upTo(index))
        return -1;
    return upTo(index) % int(audio.size());
}

std::string conversationId(const std::string& split, int index) {
    char name[32];
    std::snprintf(name, sizeof name, "conv_%03d", index);
    return split + "/" + name;
}

uint64_t conversationSeed(uint64_t corpusSeed, const std::string& split, int index) {
    const uint64_t offset = split == "test" ? kTestSeedOffset : 0;
    return mixSeed(corpusSeed, offset + uint64_t(index));
}

Json conversationEventsJson(const Conversation& conversation, const std::string& id,
                            const SynthConfig& config) {
    return {{"format", "ls-synth-events"},
            {"version", 1},
            {"generator", kSynthGenerator},
            {"simulation", true},
            {"conversation", id},
            {"seed", conversation.seed},
            {"fps", config.fps},
            {"frames", conversation.listener.frames()},
            {"sample_rate", conversation.speakerAudio.sampleRate},
            {"segments", segmentsJson(conversation.segments)},
            {"events", eventsJson(conversation.events)}};
}

Status writeCorpus(const SynthConfig& config, uint64_t seed, const std::string& outDirArg,
                   Progress& progress, const CorpusRecordings& recordings) {
    // One spelling of the root, so the tracker can tell which paths lie inside what it made.
    std::string outDir = fs::path(outDirArg).lexically_normal().string();
    while (outDir.size() > 1 && outDir.back() == '/')
        outDir.pop_back();
    LS_TRY(config.validate("synth config"));
    LS_TRY(checkRecordings(recordings, config));
    std::error_code ec;
    if (fs::exists(outDir, ec) && !fs::is_directory(outDir, ec))
        return makeError(ErrorCode::InvalidArgument,
                         outDir + ": expected a folder for the corpus, found a file");
    OutputTracker tracker;
    LS_TRY(tracker.makeDirectories(outDir));
    removePreviousCorpus(outDir);

    const MelSpectrogram mel(config.audioFeatures);
    const int total = config.trainConversations + config.testConversations;
    std::vector<ConversationRecord> records;
    Json recordingsUsed = Json::array();
    int done = 0;
    for (const std::string split : {"train", "test"}) {
        const int count = split == "train" ? config.trainConversations : config.testConversations;
        if (count == 0)
            continue;
        L2LSplit data;
        data.frames = config.windowFrames;
        for (int i = 0; i < count; ++i) {
            if (progress.isCancelled())
                return makeError(ErrorCode::Cancelled, outDir + ": corpus generation cancelled");
            const std::string id = conversationId(split, i);
            progress.update(done, total, "conversation " + id);
            const int recording = split == "train" ? recordings.recordingFor(i) : -1;
            const uint64_t convSeed = conversationSeed(seed, split, i);
            const Conversation conv =
                recording < 0
                    ? generateConversation(config, convSeed)
                    : conversationFromSpeech(config,
                                             leadingSeconds(recordings.audio[size_t(recording)],
                                                            config.conversationSeconds),
                                             convSeed);
            const std::string source =
                recording < 0 ? "synthetic" : recordings.names[size_t(recording)];
            if (recording >= 0)
                recordingsUsed.push_back({{"conversation", id}, {"recording", source}});
            const int frames = conv.listener.frames();
            LS_TRY(conv.speaker.checkFinite(id + ": speaker motion"));
            LS_TRY(conv.listener.checkFinite(id + ": listener motion"));
            LS_TRY(writeConversationFiles(conv, id, outDir + "/conversations/" + id, config, seed,
                                          tracker, recording < 0 ? std::string() : source));
            ConversationRecord record;
            record.id = id;
            record.split = split;
            record.index = i;
            record.seed = conv.seed;
            record.frames = frames;
            record.firstWindow = data.count;
            appendWindows(conv, mel.computeForMotion(conv.speakerAudio, frames), id, source, config,
                          data);
            record.windows = data.count - record.firstWindow;
            record.events = conv.events;
            records.push_back(std::move(record));
            ++done;
        }
        if (progress.isCancelled())
            return makeError(ErrorCode::Cancelled, outDir + ": corpus generation cancelled");
        LS_TRY(tracker.makeDirectories(outDir + "/" + split));
        for (const char* name : kL2LArrays)
            tracker.willWrite(l2lArrayPath(outDir, split, name));
        LS_TRY(writeL2LSplit(outDir, split, data, 0));
    }

    const Json configJson = config.toJson();
    Json conversations = Json::array();
    for (const ConversationRecord& r : records)
        conversations.push_back({{"id", r.id},
                                 {"split", r.split},
                                 {"index", r.index},
                                 {"seed", r.seed},
                                 {"frames", r.frames},
                                 {"first_window", r.firstWindow},
                                 {"windows", r.windows},
                                 {"events", eventsJson(r.events)}});
    Json allEvents = {{"format", "ls-synth-events"},
                      {"version", 1},
                      {"generator", kSynthGenerator},
                      {"simulation", true},
                      {"seed", seed},
                      {"config", configJson},
                      {"summary", summaryJson(records)},
                      {"conversations", conversations}};
    if (!recordingsUsed.empty())
        allEvents["recordings"] = recordingsUsed;
    tracker.willWrite(outDir + "/events.json");
    tracker.willWrite(outDir + "/synth_config.json");
    LS_TRY(writeJsonFile(outDir + "/events.json", allEvents));
    Json synthConfig = synthConfigFileJson(configJson, seed);
    if (!recordingsUsed.empty())
        synthConfig["recordings"] = {{"share", recordings.share}, {"names", recordings.names}};
    LS_TRY(writeJsonFile(outDir + "/synth_config.json", synthConfig));
    progress.update(total, total, "done");
    tracker.commit();
    return {};
}

Status writeSpeechConversation(const SynthConfig& config, const AudioBuffer& speech,
                               const std::string& speechName, uint64_t seed,
                               const std::string& outDir) {
    LS_TRY(config.validate("synth config"));
    if (speech.samples.empty())
        return makeError(ErrorCode::Value, speechName + ": the recording is empty");
    const Conversation conv = conversationFromSpeech(config, speech, seed);
    OutputTracker tracker;
    const std::string id = "speech/" + fs::path(speechName).stem().string();
    LS_TRY(writeConversationFiles(conv, id, outDir, config, seed, tracker));
    tracker.willWrite(outDir + "/synth_config.json");
    Json synthConfig = synthConfigFileJson(config.toJson(), seed);
    synthConfig["speech"] = fs::path(speechName).filename().string();
    LS_TRY(writeJsonFile(outDir + "/synth_config.json", synthConfig));
    tracker.commit();
    return {};
}

}  // namespace ls
