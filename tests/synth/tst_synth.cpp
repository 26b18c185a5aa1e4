#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/audio/melspectrogram.h"
#include "core/base/fileio.h"
#include "core/base/json.h"
#include "core/base/npyarray.h"
#include "core/base/rng.h"
#include "core/metrics/synchrony.h"
#include "core/motion/flamejson.h"
#include "core/motion/l2ldataset.h"
#include "core/synth/conversation.h"
#include "core/synth/corpus.h"
#include "core/synth/synthconfig.h"
#include "tests/testutil.h"

namespace fs = std::filesystem;

namespace ls {
namespace {

std::string tempDir(const std::string& name) {
    const char* env = std::getenv("LS_TEST_TMP");
    const fs::path root = env ? fs::path(env) : fs::path(LS_BINARY_DIR) / "test-tmp";
    const fs::path dir = root / "synth" / name;
    fs::remove_all(dir);
    fs::create_directories(dir.parent_path());
    return dir.string();
}

// Two short conversations: enough to exercise every output file quickly.
SynthConfig tinyConfig() {
    SynthConfig c;
    c.trainConversations = 1;
    c.testConversations = 1;
    c.conversationSeconds = 20.0;
    return c;
}

// Many long conversations for the statistics of the planted policy.
std::vector<Conversation> generateMany(const SynthConfig& config, int count, uint64_t seed) {
    std::vector<Conversation> out;
    for (int i = 0; i < count; ++i)
        out.push_back(generateConversation(config, mixSeed(seed, uint64_t(i))));
    return out;
}

std::vector<std::string> listFiles(const std::string& dir) {
    std::vector<std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file())
            files.push_back(fs::relative(e.path(), dir).string());
    std::sort(files.begin(), files.end());
    return files;
}

std::vector<uint8_t> bytesOf(const std::string& path) {
    auto r = readFileBytes(path);
    EXPECT_TRUE(r.ok()) << path;
    return r.ok() ? *r : std::vector<uint8_t>{};
}

double rms(const std::vector<float>& x, long from, long to) {
    from = std::max(0L, from);
    to = std::min(long(x.size()), to);
    double e = 0;
    for (long i = from; i < to; ++i)
        e += double(x[size_t(i)]) * x[size_t(i)];
    return to > from ? std::sqrt(e / double(to - from)) : 0.0;
}

// Head-down velocity energy of the listener: the nod signal with sway and posture removed
// (both move far slower than a 2-3 Hz nod).
std::vector<double> nodEnergy(const MotionSequence& listener) {
    const std::vector<double> pitch = listener.pitchSeries();
    std::vector<double> energy(pitch.size(), 0.0);
    for (size_t f = 1; f + 1 < pitch.size(); ++f) {
        const double v = 0.5 * (pitch[f + 1] - pitch[f - 1]);
        energy[f] = v > 0 ? v * v : 0.0;
    }
    return energy;
}

// Average nod energy k = 0..maxLag frames after the speaker's pause onsets, measured from the
// motion only (not from the responses in the log), and its peak refined by a local centroid.
double measuredNodLag(const std::vector<Conversation>& convs, int maxLag) {
    std::vector<double> xc(size_t(maxLag + 1), 0.0);
    for (const Conversation& c : convs) {
        const std::vector<double> energy = nodEnergy(c.listener);
        for (const SynthEvent& e : c.events) {
            if (e.type != "pause_onset")
                continue;
            for (int k = 0; k <= maxLag; ++k)
                if (e.frame + k < int(energy.size()))
                    xc[size_t(k)] += energy[size_t(e.frame + k)];
        }
    }
    const int peak = int(std::max_element(xc.begin(), xc.end()) - xc.begin());
    double sum = 0, weighted = 0;
    for (int k = std::max(0, peak - 3); k <= std::min(maxLag, peak + 3); ++k) {
        sum += xc[size_t(k)];
        weighted += k * xc[size_t(k)];
    }
    return weighted / sum;
}

// --- config ----------------------------------------------------------------------------------

TEST(SynthConfig, DefaultsRoundTripThroughJson) {
    const SynthConfig defaults;
    const Json json = defaults.toJson();
    auto back = SynthConfig::fromJson(json, "defaults");
    ASSERT_TRUE(back.ok()) << back.error().describe();
    EXPECT_EQ(back->toJson(), json);
    EXPECT_EQ(json["listener"]["lag_mean_frames"], 17.0);
    EXPECT_EQ(json["window_frames"], 64);
    EXPECT_EQ(json["fps"], 30.0);
    EXPECT_EQ(json["sample_rate"], 16000);
    EXPECT_EQ(json["audio_features"], MelConfig().toJson());
}

TEST(SynthConfig, ChangedValuesRoundTrip) {
    SynthConfig c;
    c.trainConversations = 3;
    c.conversationSeconds = 12.5;
    c.smoothMotion = true;
    c.speech.laughProbability = 0.4;
    c.voice.pitchMeanHz = 210;
    c.speakerMotion.swayRad = 0.02;
    c.listener.lagMeanFrames = 10;
    c.listener.nodCyclesMax = 2;
    c.audioFeatures.scale = "power";
    auto back = SynthConfig::fromJson(c.toJson(), "changed");
    ASSERT_TRUE(back.ok()) << back.error().describe();
    EXPECT_EQ(back->toJson(), c.toJson());
    EXPECT_EQ(back->listener.lagMeanFrames, 10);
    EXPECT_EQ(back->audioFeatures.scale, "power");
    EXPECT_TRUE(back->smoothMotion);
}

TEST(SynthConfig, MissingKeysKeepDefaults) {
    auto c = SynthConfig::fromJson(Json::parse(R"({"listener": {"p_nod": 0.3}})"), "partial");
    ASSERT_TRUE(c.ok()) << c.error().describe();
    EXPECT_EQ(c->listener.pNod, 0.3);
    EXPECT_EQ(c->listener.lagMeanFrames, 17.0);
    EXPECT_EQ(c->trainConversations, 8);
    // Feature rates follow the corpus' own rates when not given.
    auto r = SynthConfig::fromJson(Json::parse(R"({"fps": 25, "sample_rate": 22050})"), "rates");
    ASSERT_TRUE(r.ok()) << r.error().describe();
    EXPECT_EQ(r->audioFeatures.motionFps, 25.0);
    EXPECT_EQ(r->audioFeatures.sampleRate, 22050);
}

TEST(SynthConfig, UnknownKeysAreInvalidArgumentNamingTheKey) {
    const std::pair<const char*, const char*> cases[] = {
        {R"({"fsp": 30})", "fsp"},
        {R"({"listener": {"p_nodd": 0.5}})", "listener.p_nodd"},
        {R"({"speach": {}})", "speach"},
        {R"({"audio_features": {"n_melz": 128}})", "audio_features.n_melz"},
    };
    for (const auto& [text, key] : cases) {
        auto c = SynthConfig::fromJson(Json::parse(text), "cfg.json");
        ASSERT_FALSE(c.ok()) << text;
        EXPECT_EQ(c.error().code, ErrorCode::InvalidArgument) << c.error().describe();
        EXPECT_NE(c.error().message.find(key), std::string::npos) << c.error().message;
        EXPECT_NE(c.error().message.find("cfg.json"), std::string::npos) << c.error().message;
    }
}

TEST(SynthConfig, BadValuesAreValueErrorsNamingTheKey) {
    const std::pair<const char*, const char*> cases[] = {
        {R"({"listener": {"p_nod": 1.5}})", "listener.p_nod"},
        {R"({"fps": "30"})", "fps"},
        {R"({"train_conversations": 2.5})", "train_conversations"},
        {R"({"train_conversations": -1})", "train_conversations"},
        {R"({"smooth_motion": 1})", "smooth_motion"},
        {R"({"listener": []})", "listener"},
        {R"({"speech": {"pause_min_seconds": 2.0, "pause_max_seconds": 1.0}})",
         "speech.pause_max_seconds"},
        {R"({"listener": {"nod_cycles_min": 3, "nod_cycles_max": 2}})", "listener.nod_cycles_max"},
        {R"({"conversation_seconds": 1.5})", "conversation_seconds"},
        {R"({"audio_features": {"n_mels": 64}})", "n_mels"},
        {R"({"audio_features": {"motion_fps": 25}})", "motion_fps"},
        {R"({"voice": {"amplitude": null}})", "voice.amplitude"},
    };
    for (const auto& [text, key] : cases) {
        auto c = SynthConfig::fromJson(Json::parse(text), "cfg.json");
        ASSERT_FALSE(c.ok()) << text;
        EXPECT_EQ(c.error().code, ErrorCode::Value) << c.error().describe();
        EXPECT_NE(c.error().message.find(key), std::string::npos) << c.error().message;
    }
    SynthConfig bad;
    bad.listener.pAlt = -0.1;
    EXPECT_FALSE(bad.validate("code").ok());
}

TEST(SynthConfig, LoadsBareFilesAndWrittenConfigs) {
    const std::string dir = tempDir("load");
    fs::create_directories(dir);
    ASSERT_TRUE(
        writeJsonFile(dir + "/bare.json", Json::parse(R"({"test_conversations": 5})")).ok());
    auto bare = loadSynthConfig(dir + "/bare.json");
    ASSERT_TRUE(bare.ok()) << bare.error().describe();
    EXPECT_EQ(bare->testConversations, 5);

    SynthConfig c = tinyConfig();
    c.listener.lagMeanFrames = 12;
    ASSERT_TRUE(writeCorpus(c, 4242, dir + "/corpus").ok());
    uint64_t seed = 0;
    auto written = loadSynthConfig(dir + "/corpus/synth_config.json", &seed);
    ASSERT_TRUE(written.ok()) << written.error().describe();
    EXPECT_EQ(seed, 4242u);
    EXPECT_EQ(written->toJson(), c.toJson());

    auto missing = loadSynthConfig(dir + "/nope.json");
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("nope.json"), std::string::npos);
}

TEST(SynthConfig, EveryKeyIsDocumented) {
    auto doc = readFileText(std::string(LS_SOURCE_DIR) + "/docs/synthetic.md");
    ASSERT_TRUE(doc.ok()) << doc.error().describe();
    const Json json = SynthConfig().toJson();
    for (auto it = json.begin(); it != json.end(); ++it) {
        EXPECT_NE(doc->find("`" + it.key() + "`"), std::string::npos) << it.key();
        if (it->is_object() && it.key() != "audio_features") {
            for (auto k = it->begin(); k != it->end(); ++k)
                EXPECT_NE(doc->find("`" + k.key() + "`"), std::string::npos)
                    << it.key() << "." << k.key();
        }
    }
}

// --- one conversation ------------------------------------------------------------------------

TEST(Conversation, ShapesFiniteAndPlausibleRanges) {
    const SynthConfig c = tinyConfig();
    const Conversation conv = generateConversation(c, 7);
    const int frames = c.conversationFrames();
    ASSERT_EQ(frames, 600);
    EXPECT_EQ(conv.speaker.frames(), frames);
    EXPECT_EQ(conv.listener.frames(), frames);
    EXPECT_EQ(conv.speakerAudio.sampleRate, 16000);
    EXPECT_EQ(conv.speakerAudio.samples.size(), size_t(320000));
    EXPECT_TRUE(conv.speaker.checkFinite("speaker").ok());
    EXPECT_TRUE(conv.listener.checkFinite("listener").ok());
    for (float s : conv.speakerAudio.samples)
        ASSERT_TRUE(std::isfinite(s) && std::fabs(s) <= 1.0f);
    for (const MotionSequence* m : {&conv.speaker, &conv.listener}) {
        for (int t = 0; t < frames; ++t) {
            EXPECT_LE(m->expression(t).cwiseAbs().maxCoeff(), 2.0f + 1e-6f);
            EXPECT_LE(m->globalRotation(t).norm(), 0.3f * std::sqrt(3.0f));
            const EulerAngles e = m->headEuler(t);
            EXPECT_LE(std::fabs(e.pitch), 0.3 + 1e-4);
            const Eigen::Vector3f jaw = m->jaw(t);
            EXPECT_GE(jaw.x(), 0.0f);
            EXPECT_LE(jaw.x(), 0.3f);
        }
    }
    // Segments tile the conversation and contain pauses and utterances.
    ASSERT_FALSE(conv.segments.empty());
    EXPECT_EQ(conv.segments.front().start, 0.0);
    EXPECT_NEAR(conv.segments.back().end, 20.0, 1e-9);
    for (size_t i = 1; i < conv.segments.size(); ++i)
        EXPECT_NEAR(conv.segments[i].start, conv.segments[i - 1].end, 1e-9);
    std::map<std::string, int> kinds;
    for (const SpeechSegment& s : conv.segments)
        ++kinds[s.kind];
    EXPECT_GT(kinds["utterance"], 3);
    EXPECT_GT(kinds["pause"], 3);
    // Events are sorted and inside the conversation.
    for (size_t i = 0; i < conv.events.size(); ++i) {
        EXPECT_GE(conv.events[i].frame, 0);
        EXPECT_LT(conv.events[i].frame, frames);
        if (i > 0) {
            EXPECT_LE(conv.events[i - 1].frame, conv.events[i].frame);
        }
    }
}

TEST(Conversation, SameSeedSameConversationOtherSeedDiffers) {
    const SynthConfig c = tinyConfig();
    const Conversation a = generateConversation(c, 99);
    const Conversation b = generateConversation(c, 99);
    const Conversation d = generateConversation(c, 100);
    EXPECT_EQ(a.speakerAudio.samples, b.speakerAudio.samples);
    EXPECT_TRUE(a.speaker.data() == b.speaker.data());
    EXPECT_TRUE(a.listener.data() == b.listener.data());
    EXPECT_NE(a.speakerAudio.samples, d.speakerAudio.samples);
    EXPECT_FALSE(a.listener.data() == d.listener.data());
}

TEST(Conversation, OptionalBilateralSmoothingKeepsTheTiming) {
    SynthConfig c = tinyConfig();
    const Conversation raw = generateConversation(c, 21);
    c.smoothMotion = true;
    const Conversation smooth = generateConversation(c, 21);
    EXPECT_TRUE(smooth.listener.checkFinite("smoothed listener").ok());
    EXPECT_FALSE(raw.listener.data() == smooth.listener.data());
    ASSERT_EQ(raw.events.size(), smooth.events.size());
    for (size_t i = 0; i < raw.events.size(); ++i)
        EXPECT_EQ(raw.events[i].responseFrame, smooth.events[i].responseFrame);
    EXPECT_LT((raw.listener.data() - smooth.listener.data()).cwiseAbs().maxCoeff(), 0.5f);
}

TEST(Conversation, AudioIsSilentInPausesAndLoudInUtterances) {
    SynthConfig c = tinyConfig();
    c.conversationSeconds = 60;
    const Conversation conv = generateConversation(c, 3);
    const std::vector<float>& x = conv.speakerAudio.samples;
    const double sr = c.sampleRate;
    int pauses = 0, utterances = 0;
    for (const SpeechSegment& s : conv.segments) {
        if (s.kind == "pause" && s.end - s.start > 0.2) {
            // 30 ms margin: the vocal-tract resonators ring out for a few ms after speech.
            const double r = rms(x, std::lround((s.start + 0.03) * sr), std::lround(s.end * sr));
            EXPECT_LT(r, 0.005) << "pause at " << s.start;
            ++pauses;
        } else if (s.kind == "utterance") {
            const double r = rms(x, std::lround(s.start * sr), std::lround(s.end * sr));
            EXPECT_GT(r, 0.04) << "utterance at " << s.start;
            ++utterances;
        } else if (s.kind == "laugh") {
            EXPECT_GT(rms(x, std::lround(s.start * sr), std::lround(s.end * sr)), 0.02);
        }
    }
    EXPECT_GT(pauses, 10);
    EXPECT_GT(utterances, 10);
}

TEST(Conversation, MelSpectrogramShowsFormantsAndSilentPauses) {
    SynthConfig c = tinyConfig();
    c.conversationSeconds = 30;
    const Conversation conv = generateConversation(c, 5);
    const int frames = c.conversationFrames();
    const Eigen::MatrixXf mel =
        MelSpectrogram(c.audioFeatures).computeForMotion(conv.speakerAudio, frames);
    ASSERT_EQ(mel.rows(), 4 * frames);
    ASSERT_EQ(mel.cols(), 128);
    ASSERT_TRUE(mel.allFinite());
    // Mean log-mel level (dB) of rows inside utterance cores vs inside pause cores.
    double speech = 0, silence = 0, low = 0, high = 0;
    int nSpeech = 0, nSilence = 0;
    for (int r = 0; r < mel.rows(); ++r) {
        const double t = r / 120.0;
        for (const SpeechSegment& s : conv.segments) {
            if (t < s.start + 0.1 || t > s.end - 0.1)
                continue;
            if (s.kind == "utterance") {
                speech += mel.row(r).mean();
                low += mel.row(r).segment(5, 35).mean();     // ~150 Hz .. 1 kHz: F1 region
                high += mel.row(r).segment(118, 10).mean();  // ~6.5 .. 8 kHz
                ++nSpeech;
            } else if (s.kind == "pause") {
                silence += mel.row(r).mean();
                ++nSilence;
            }
        }
    }
    ASSERT_GT(nSpeech, 100);
    ASSERT_GT(nSilence, 100);
    EXPECT_GT(speech / nSpeech - silence / nSilence, 20.0);
    EXPECT_GT(low / nSpeech - high / nSpeech, 15.0);
}

TEST(Conversation, SpeakerMotionFollowsSpeechAndListenerJawStaysStill) {
    SynthConfig c = tinyConfig();
    c.conversationSeconds = 60;
    c.speech.laughProbability = 0.4;
    const Conversation conv = generateConversation(c, 11);
    const int frames = c.conversationFrames();
    const double samplesPerFrame = c.sampleRate / c.fps;
    std::vector<double> loudness, jaw, listenerJaw;
    for (int t = 0; t < frames; ++t) {
        loudness.push_back(rms(conv.speakerAudio.samples, std::lround(t * samplesPerFrame),
                               std::lround((t + 1) * samplesPerFrame)));
        jaw.push_back(conv.speaker.jaw(t).x());
        listenerJaw.push_back(conv.listener.jaw(t).x());
    }
    EXPECT_GT(pearson(loudness, jaw), 0.5);
    const auto [jmin, jmax] = std::minmax_element(jaw.begin(), jaw.end());
    EXPECT_GT(*jmax - *jmin, 0.15);
    const auto [lmin, lmax] = std::minmax_element(listenerJaw.begin(), listenerJaw.end());
    EXPECT_LT(*lmax - *lmin, 0.02);
    EXPECT_LT(*lmax, 0.03);

    // The speaker smiles while laughing.
    double laughSmile = 0, talkSmile = 0;
    int nLaugh = 0, nTalk = 0;
    for (const SpeechSegment& s : conv.segments) {
        for (int t = int(s.start * c.fps); t < std::min(frames, int(s.end * c.fps)); ++t) {
            if (s.kind == "laugh") {
                laughSmile += conv.speaker.expression(t)(kSynthSmile);
                ++nLaugh;
            } else if (s.kind == "utterance") {
                talkSmile += conv.speaker.expression(t)(kSynthSmile);
                ++nTalk;
            }
        }
    }
    ASSERT_GT(nLaugh, 0);
    EXPECT_GT(laughSmile / nLaugh - talkSmile / nTalk, 0.5);
}

// --- the planted listener policy --------------------------------------------------------------

class ListenerLag : public ::testing::TestWithParam<double> {};

TEST_P(ListenerLag, EventLogAndMotionRecoverTheConfiguredLag) {
    SynthConfig c;
    c.listener.lagMeanFrames = GetParam();
    const std::vector<Conversation> convs = generateMany(c, 10, 2024);
    double lagSum = 0;
    int responses = 0;
    for (const Conversation& conv : convs) {
        for (const SynthEvent& e : conv.events) {
            if (e.response.empty() || e.response == "none")
                continue;
            EXPECT_EQ(e.responseFrame - e.frame, e.lagFrames);
            EXPECT_GE(e.lagFrames, 0);
            lagSum += e.lagFrames;
            ++responses;
        }
    }
    ASSERT_GT(responses, 100);
    EXPECT_NEAR(lagSum / responses, GetParam(), 1.5);

    // From the motion alone: nod energy after pause onsets peaks at the lag plus the time a
    // nod takes to reach its fastest downward motion (a quarter cycle at the mean frequency).
    const double quarterCycle =
        c.fps / (4.0 * 0.5 * (c.listener.nodFreqMinHz + c.listener.nodFreqMaxHz));
    const double measured = measuredNodLag(convs, 60);
    EXPECT_NEAR(measured - quarterCycle, GetParam(), 1.5) << "measured peak " << measured;
}

INSTANTIATE_TEST_SUITE_P(LagMeans, ListenerLag, ::testing::Values(17.0, 10.0));

TEST(ListenerPolicy, MeasuredLagShiftsWithTheConfiguredLag) {
    SynthConfig c;
    c.listener.lagMeanFrames = 17;
    const double at17 = measuredNodLag(generateMany(c, 8, 77), 60);
    c.listener.lagMeanFrames = 10;
    const double at10 = measuredNodLag(generateMany(c, 8, 77), 60);
    EXPECT_NEAR(at17 - at10, 7.0, 1.0);
}

TEST(ListenerPolicy, ResponseRatesMatchTheProbabilities) {
    SynthConfig c;
    c.speech.laughProbability = 0.4;
    const std::vector<Conversation> convs = generateMany(c, 10, 555);
    int pauses = 0, nods = 0, alts = 0, brows = 0, laughs = 0, mirrors = 0, detectedNods = 0;
    for (const Conversation& conv : convs) {
        const std::vector<double> energy = nodEnergy(conv.listener);
        for (const SynthEvent& e : conv.events) {
            if (e.type == "pause_onset") {
                ++pauses;
                nods += e.response == "nod";
                alts += e.response == "brow_raise" || e.response == "smile";
                brows += e.response == "brow_raise";
                // Motion-side check: a clear downward head movement within the lag window.
                const double lag = c.listener.lagMeanFrames;
                const double threshold = std::pow(
                    0.35 * c.listener.nodAmplitudeRad * M_PI * c.listener.nodFreqMinHz / c.fps,
                    2.0);
                double peak = 0;
                for (int k = int(lag - 9); k <= int(lag + 14); ++k)
                    if (e.frame + k < int(energy.size()))
                        peak = std::max(peak, energy[size_t(e.frame + k)]);
                detectedNods += peak > threshold;
            } else if (e.type == "laugh") {
                ++laughs;
                mirrors += e.response == "mirror_smile";
                EXPECT_TRUE(e.response == "mirror_smile" || e.response == "none");
            } else {
                EXPECT_EQ(e.type, "emphasis");
                EXPECT_EQ(e.response, "");
            }
        }
    }
    ASSERT_GT(pauses, 150);
    ASSERT_GT(laughs, 40);
    const ListenerStyle& s = c.listener;
    EXPECT_NEAR(double(nods) / pauses, s.pNod, 0.08);
    EXPECT_NEAR(double(alts) / pauses, (1 - s.pNod) * s.pAlt, 0.08);
    EXPECT_NEAR(double(brows) / std::max(alts, 1), s.altBrowFraction, 0.2);
    EXPECT_NEAR(double(mirrors) / laughs, s.pSmile, 0.15);
    EXPECT_NEAR(double(detectedNods) / pauses, s.pNod, 0.1);
}

TEST(ListenerPolicy, MirrorSmileIsHeldPastTheLaughter) {
    SynthConfig c = tinyConfig();
    c.conversationSeconds = 60;
    c.speech.laughProbability = 0.5;
    c.listener.pSmile = 1.0;
    int checked = 0;
    for (const Conversation& conv : generateMany(c, 3, 8)) {
        for (const SynthEvent& e : conv.events) {
            if (e.type != "laugh" || e.responseEndFrame >= conv.listener.frames())
                continue;
            EXPECT_EQ(e.response, "mirror_smile");
            // Still smiling (near full amplitude) just before the hold ends.
            const int heldUntil =
                e.endFrame + e.lagFrames + int(c.listener.smileHoldSeconds * c.fps) - 3;
            EXPECT_GT(conv.listener.expression(heldUntil)(kSynthSmile), 0.6 * e.amplitude);
            ++checked;
        }
    }
    EXPECT_GT(checked, 5);
}

TEST(ListenerPolicy, ChangingAProbabilityOnlyFlipsChoices) {
    SynthConfig c = tinyConfig();
    c.conversationSeconds = 60;
    const Conversation a = generateConversation(c, 31);
    c.listener.pNod = 0.2;
    const Conversation b = generateConversation(c, 31);
    ASSERT_EQ(a.events.size(), b.events.size());
    int flipped = 0;
    for (size_t i = 0; i < a.events.size(); ++i) {
        EXPECT_EQ(a.events[i].frame, b.events[i].frame);
        if (a.events[i].response == b.events[i].response && a.events[i].response != "none") {
            EXPECT_EQ(a.events[i].lagFrames, b.events[i].lagFrames);
        }
        flipped += a.events[i].response != b.events[i].response;
    }
    EXPECT_GT(flipped, 0);
    EXPECT_EQ(a.speakerAudio.samples, b.speakerAudio.samples);
    EXPECT_TRUE(a.speaker.data() == b.speaker.data());
}

TEST(ListenerPolicy, RedrawnListenerKeepsTheCuesAndRedrawsTheResponses) {
    SynthConfig c = tinyConfig();
    c.conversationSeconds = 60;
    c.smoothMotion = true;
    const Conversation conv = generateConversation(c, 41);
    const int frames = conv.listener.frames();
    // The conversation's own seed reproduces its listener and its responses exactly.
    std::vector<SynthEvent> same;
    const MotionSequence own = redrawListener(conv.events, c, frames, conv.seed, &same);
    EXPECT_TRUE(own.data() == conv.listener.data());
    ASSERT_EQ(same.size(), conv.events.size());
    for (size_t i = 0; i < same.size(); ++i) {
        EXPECT_EQ(same[i].response, conv.events[i].response);
        EXPECT_EQ(same[i].responseFrame, conv.events[i].responseFrame);
    }
    // Another seed: the same cues, other choices, other motion.
    std::vector<SynthEvent> other;
    const MotionSequence redrawn = redrawListener(conv.events, c, frames, conv.seed + 1, &other);
    EXPECT_EQ(redrawn.frames(), frames);
    EXPECT_TRUE(redrawn.checkFinite("redrawn listener").ok());
    EXPECT_FALSE(redrawn.data() == conv.listener.data());
    ASSERT_EQ(other.size(), conv.events.size());
    int policyCues = 0, changed = 0;
    for (size_t i = 0; i < other.size(); ++i) {
        EXPECT_EQ(other[i].type, conv.events[i].type);
        EXPECT_EQ(other[i].frame, conv.events[i].frame);
        if (other[i].type == "pause_onset" || other[i].type == "laugh") {
            ++policyCues;
            EXPECT_FALSE(other[i].response.empty());
            changed += other[i].response != conv.events[i].response ||
                       other[i].responseFrame != conv.events[i].responseFrame;
        }
    }
    EXPECT_GT(policyCues, 10);
    EXPECT_GT(changed, policyCues / 4);
}

// --- the corpus on disk ----------------------------------------------------------------------

TEST(Corpus, SameSeedGivesIdenticalBytesInEveryFile) {
    const std::string a = tempDir("same_a"), b = tempDir("same_b");
    ASSERT_TRUE(writeCorpus(tinyConfig(), 123, a).ok());
    ASSERT_TRUE(writeCorpus(tinyConfig(), 123, b).ok());
    const std::vector<std::string> files = listFiles(a);
    EXPECT_EQ(files, listFiles(b));
    EXPECT_EQ(files.size(), size_t(4 * 2 + 6 * 2 + 2));
    for (const std::string& f : files)
        EXPECT_TRUE(bytesOf(a + "/" + f) == bytesOf(b + "/" + f)) << f;
}

TEST(Corpus, DifferentSeedGivesDifferentData) {
    const std::string a = tempDir("diff_a"), b = tempDir("diff_b");
    ASSERT_TRUE(writeCorpus(tinyConfig(), 1, a).ok());
    ASSERT_TRUE(writeCorpus(tinyConfig(), 2, b).ok());
    for (const char* f :
         {"train/p0_list_faces_clean_deca.npy", "train/p1_speak_audio_clean_deca.npy",
          "test/p1_speak_faces_clean_deca.npy", "conversations/train/conv_000/speaker.wav",
          "events.json"})
        EXPECT_FALSE(bytesOf(a + "/" + f) == bytesOf(b + "/" + f)) << f;
}

TEST(Corpus, WritesTheReleasedShapesAndRawConversations) {
    const std::string dir = tempDir("shapes");
    const SynthConfig c = tinyConfig();
    ASSERT_TRUE(writeCorpus(c, 5, dir).ok());
    const int perConv = c.windowsPerConversation();
    ASSERT_EQ(perConv, (600 - 64) / 32 + 1);
    for (const char* split : {"train", "test"}) {
        const std::string d = dir + "/" + split + "/";
        const size_t n = size_t(perConv);
        for (const auto& [file, shape] : std::vector<std::pair<std::string, std::vector<size_t>>>{
                 {"p0_list_faces_clean_deca.npy", {n, 64, 184}},
                 {"p1_speak_faces_clean_deca.npy", {n, 64, 184}},
                 {"p1_speak_audio_clean_deca.npy", {n, 256, 128}},
                 {"p1_speak_files_clean_deca.npy", {n, 64, 3}}}) {
            auto a = readNpy(d + file);
            ASSERT_TRUE(a.ok()) << a.error().describe();
            EXPECT_EQ(a->shape, shape) << file;
        }
        auto faces = readNpy(d + "p0_list_faces_clean_deca.npy");
        auto values = faces->toFloats();
        for (size_t r = 0; r < n * 64; ++r)
            for (size_t k = 56; k < 184; ++k)
                ASSERT_EQ((*values)[r * 184 + k], 0.0f);
        auto split0 = readL2LSplit(dir, split);
        ASSERT_TRUE(split0.ok()) << split0.error().describe();
        EXPECT_EQ(split0->count, perConv);
        EXPECT_EQ(split0->files[0], std::string(split) + "/conv_000");
        EXPECT_EQ(split0->files[1], "synthetic");
        EXPECT_EQ(split0->files[3 * 64 + 2], "32");  // window 1, frame 0 -> frame 32
        for (float v : split0->audio)
            ASSERT_TRUE(std::isfinite(v));

        const std::string conv = dir + "/conversations/" + split + "/conv_000/";
        for (const char* f : {"speaker_motion.npy", "listener_motion.npy"}) {
            auto m = readNpy(conv + f);
            ASSERT_TRUE(m.ok()) << m.error().describe();
            EXPECT_EQ(m->shape, (std::vector<size_t>{600, 56}));
            EXPECT_EQ(m->dtype, DType::Float32);
        }
        auto wav = readWav(conv + "speaker.wav");
        ASSERT_TRUE(wav.ok()) << wav.error().describe();
        EXPECT_EQ(wav->sampleRate, 16000);
        EXPECT_EQ(wav->samples.size(), size_t(320000));
        auto flame = readFlameJson(conv + "listener.json");
        ASSERT_TRUE(flame.ok()) << flame.error().describe();
        EXPECT_EQ(flame->motion.frames(), 600);
        const Json provenance = Json::parse(flame->provenanceJson);
        EXPECT_EQ(provenance["conversation"], std::string(split) + "/conv_000");
        EXPECT_EQ(provenance["corpus_seed"], 5);
        EXPECT_EQ(provenance["seed"], conversationSeed(5, split, 0));
        auto events = readJsonFile(conv + "events.json");
        ASSERT_TRUE(events.ok());
        EXPECT_EQ((*events)["conversation"], std::string(split) + "/conv_000");
        EXPECT_FALSE((*events)["events"].empty());
    }
    auto all = readJsonFile(dir + "/events.json");
    ASSERT_TRUE(all.ok());
    EXPECT_EQ((*all)["seed"], 5);
    EXPECT_EQ((*all)["config"], c.toJson());
    EXPECT_EQ((*all)["conversations"].size(), 2u);
    EXPECT_TRUE((*all)["summary"].contains("nod_rate"));
}

TEST(Corpus, WindowsAreCutFromTheWrittenConversations) {
    const std::string dir = tempDir("windows");
    const SynthConfig c = tinyConfig();
    ASSERT_TRUE(writeCorpus(c, 8, dir).ok());
    auto split = readL2LSplit(dir, "test");
    ASSERT_TRUE(split.ok()) << split.error().describe();
    const Conversation conv = generateConversation(c, conversationSeed(8, "test", 0));
    const Eigen::MatrixXf mel =
        MelSpectrogram(c.audioFeatures).computeForMotion(conv.speakerAudio, 600);
    for (int w : {0, 3, split->count - 1}) {
        const int start = w * c.windowStride;
        const MotionSequence listener = split->listenerSequence(w);
        const MotionSequence speaker = split->speakerSequence(w);
        EXPECT_TRUE(listener.data() == conv.listener.slice(start, 64).data()) << w;
        EXPECT_TRUE(speaker.data() == conv.speaker.slice(start, 64).data()) << w;
        for (int r : {0, 100, 255})
            for (int k : {0, 64, 127})
                EXPECT_EQ(split->audio[(size_t(w) * 256 + size_t(r)) * 128 + size_t(k)],
                          mel(4 * start + r, k));
    }
}

TEST(Corpus, ReportsProgressAndHonoursCancellation) {
    const std::string dir = tempDir("progress");
    std::vector<int64_t> done;
    CallbackProgress progress([&](int64_t d, int64_t total, std::string_view) {
        EXPECT_EQ(total, 2);
        done.push_back(d);
    });
    ASSERT_TRUE(writeCorpus(tinyConfig(), 1, dir, progress).ok());
    EXPECT_EQ(done, (std::vector<int64_t>{0, 1, 2}));

    const std::string cancelled = tempDir("cancelled");
    // Cancel after the first conversation: the call stops and leaves nothing behind.
    test::CancelAfter cancelAfterFirst(1);
    auto status = writeCorpus(tinyConfig(), 1, cancelled, cancelAfterFirst);
    ASSERT_FALSE(status.ok());
    EXPECT_EQ(status.error().code, ErrorCode::Cancelled);
    EXPECT_FALSE(fs::exists(cancelled));
}

TEST(Corpus, ReplacesAnEarlierCorpusAndKeepsOtherFiles) {
    const std::string dir = tempDir("overwrite");
    fs::create_directories(dir);
    std::ofstream(dir + "/keep.txt") << "user data";
    SynthConfig bigger = tinyConfig();
    bigger.trainConversations = 2;
    ASSERT_TRUE(writeCorpus(bigger, 1, dir).ok());
    ASSERT_TRUE(fs::exists(dir + "/conversations/train/conv_001/speaker.wav"));
    // A smaller corpus over it: no stale conversation survives, the user's file does.
    ASSERT_TRUE(writeCorpus(tinyConfig(), 2, dir + "/").ok());
    EXPECT_FALSE(fs::exists(dir + "/conversations/train/conv_001"));
    EXPECT_TRUE(fs::exists(dir + "/keep.txt"));
    const std::string fresh = tempDir("overwrite_fresh");
    ASSERT_TRUE(writeCorpus(tinyConfig(), 2, fresh).ok());
    std::vector<std::string> files = listFiles(dir);
    files.erase(std::find(files.begin(), files.end(), "keep.txt"));
    EXPECT_EQ(files, listFiles(fresh));
    for (const std::string& f : files)
        EXPECT_TRUE(bytesOf(dir + "/" + f) == bytesOf(fresh + "/" + f)) << f;

    // A cancelled run into an existing folder removes only what it created.
    const std::string mixed = tempDir("cancel_existing");
    fs::create_directories(mixed);
    std::ofstream(mixed + "/notes.txt") << "user data";
    test::CancelAfter cancelAfterFirst(1);
    auto status = writeCorpus(tinyConfig(), 1, mixed, cancelAfterFirst);
    ASSERT_FALSE(status.ok());
    EXPECT_EQ(status.error().code, ErrorCode::Cancelled);
    EXPECT_EQ(listFiles(mixed), std::vector<std::string>{"notes.txt"});
    EXPECT_EQ(std::distance(fs::directory_iterator(mixed), fs::directory_iterator()), 1);

    // A file where the folder should be is refused.
    const std::string file = tempDir("a_file");
    std::ofstream(file) << "x";
    auto onFile = writeCorpus(tinyConfig(), 1, file);
    ASSERT_FALSE(onFile.ok());
    EXPECT_EQ(onFile.error().code, ErrorCode::InvalidArgument);
}

TEST(Corpus, RecordingsSpeakForAShareOfTheTrainConversations) {
    CorpusRecordings none;
    EXPECT_EQ(none.recordingFor(0), -1);
    SynthConfig c = tinyConfig();
    c.trainConversations = 4;
    c.conversationSeconds = 10.0;
    // Two "recordings": a synthetic voice's first 8 s, and 14 s of another (cut to 10 s).
    const auto voice = [&](uint64_t seed, double seconds) {
        SynthConfig longer = c;
        longer.conversationSeconds = 20.0;
        AudioBuffer a = generateConversation(longer, seed).speakerAudio;
        a.samples.resize(size_t(seconds * a.sampleRate));
        return a;
    };
    CorpusRecordings r;
    r.names = {"short.wav", "long.wav"};
    r.audio = {voice(41, 8.0), voice(42, 14.0)};
    r.share = 0.5;
    EXPECT_EQ(r.recordingFor(0), -1);
    EXPECT_EQ(r.recordingFor(1), 0);
    EXPECT_EQ(r.recordingFor(2), -1);
    EXPECT_EQ(r.recordingFor(3), 1);

    const std::string dir = tempDir("recordings");
    ASSERT_TRUE(writeCorpus(c, 3, dir, nullProgress(), r).ok());
    auto split = readL2LSplit(dir, "train");
    ASSERT_TRUE(split.ok()) << split.error().describe();
    std::map<std::string, std::map<std::string, int>> windows;  // conversation -> source -> n
    for (int w = 0; w < split->count; ++w)
        ++windows[split->files[size_t(w) * 64 * 3]][split->files[size_t(w) * 64 * 3 + 1]];
    const int full = c.windowsPerConversation();
    EXPECT_EQ(windows["train/conv_000"]["synthetic"], full);
    EXPECT_EQ(windows["train/conv_001"]["short.wav"], (240 - 64) / 32 + 1);
    EXPECT_EQ(windows["train/conv_002"]["synthetic"], full);
    EXPECT_EQ(windows["train/conv_003"]["long.wav"], full);
    // The spoken conversation's audio is the recording; its listener answers its pauses.
    auto events = readJsonFile(dir + "/conversations/train/conv_001/events.json");
    ASSERT_TRUE(events.ok());
    EXPECT_EQ((*events)["recording"], "short.wav");
    int pauses = 0;
    for (const Json& e : (*events)["events"])
        pauses += e["type"] == "pause_onset";
    EXPECT_GT(pauses, 0);
    auto all = readJsonFile(dir + "/events.json");
    ASSERT_TRUE(all.ok());
    ASSERT_EQ((*all)["recordings"].size(), 2u);
    EXPECT_EQ((*all)["recordings"][1]["conversation"], "train/conv_003");
    auto config = readJsonFile(dir + "/synth_config.json");
    ASSERT_TRUE(config.ok());
    EXPECT_EQ((*config)["recordings"]["names"][0], "short.wav");
    // The test split stays synthetic, identical to a corpus made without recordings.
    const std::string plain = tempDir("recordings_plain");
    ASSERT_TRUE(writeCorpus(c, 3, plain).ok());
    EXPECT_TRUE(bytesOf(dir + "/test/p0_list_faces_clean_deca.npy") ==
                bytesOf(plain + "/test/p0_list_faces_clean_deca.npy"));

    // A recording shorter than one window, and a share outside [0, 1], are refused by name.
    CorpusRecordings tooShort = r;
    tooShort.audio[0].samples.resize(16000);
    auto shortStatus = writeCorpus(c, 3, tempDir("recordings_short"), nullProgress(), tooShort);
    ASSERT_FALSE(shortStatus.ok());
    EXPECT_NE(shortStatus.error().message.find("short.wav"), std::string::npos);
    CorpusRecordings badShare = r;
    badShare.share = 1.5;
    EXPECT_FALSE(writeCorpus(c, 3, tempDir("recordings_share"), nullProgress(), badShare).ok());
}

}  // namespace
}  // namespace ls
