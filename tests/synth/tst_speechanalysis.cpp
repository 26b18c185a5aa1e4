#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/base/fileio.h"
#include "core/base/rng.h"
#include "core/synth/corpus.h"
#include "core/synth/speechanalysis.h"
#include "core/synth/synthconfig.h"
#include "tests/testutil.h"

using namespace ls;

namespace {

// A synthetic conversation is a recording whose structure we know.
const Conversation& knownConversation() {
    static const Conversation conv = [] {
        SynthConfig config;
        config.conversationSeconds = 60;
        return generateConversation(config, 5);
    }();
    return conv;
}

int matched(const std::vector<double>& truth, const std::vector<double>& found, double tolerance) {
    int n = 0;
    for (double t : truth)
        for (double f : found)
            if (std::abs(t - f) <= tolerance) {
                ++n;
                break;
            }
    return n;
}

}  // namespace

TEST(SpeechAnalysis, FindsThePausesAndLaughsOfAKnownRecording) {
    const Conversation& conv = knownConversation();
    const SpeechAnalysis a = analyseSpeech(conv.speakerAudio);
    EXPECT_NEAR(a.duration, conv.speakerAudio.durationSeconds(), 1e-9);

    std::vector<double> truePauses, trueLaughs, foundPauses, foundLaughs;
    for (const SpeechSegment& s : conv.segments) {
        if (s.kind == "pause" && s.start > 0.0 && s.end - s.start >= 0.3)
            truePauses.push_back(s.start);
        if (s.kind == "laugh")
            trueLaughs.push_back(s.start);
    }
    for (const auto& p : a.pauses)
        foundPauses.push_back(p.first);
    for (const auto& l : a.laughs)
        foundLaughs.push_back(l.start);
    ASSERT_GE(truePauses.size(), 8u);
    // Pause onsets within 100 ms: at least 80% recall, and few invented pauses.
    EXPECT_GE(matched(truePauses, foundPauses, 0.10), int(0.8 * truePauses.size()));
    EXPECT_LE(foundPauses.size(), truePauses.size() + 3 + trueLaughs.size());
    if (!trueLaughs.empty()) {
        EXPECT_GE(matched(trueLaughs, foundLaughs, 0.25), int(0.5 * trueLaughs.size()));
    }
    EXPECT_LE(foundLaughs.size(), trueLaughs.size() + 1);

    // Syllables at a speaking rate, segments tile the recording in order.
    EXPECT_GT(a.syllables.size(), size_t(a.duration * 1.5));
    double cursor = 0;
    for (const SpeechSegment& s : a.segments) {
        EXPECT_NEAR(s.start, cursor, 1e-9);
        EXPECT_GT(s.end, s.start);
        cursor = s.end;
    }
    EXPECT_NEAR(cursor, a.duration, 0.02);
    EXPECT_GT(a.medianF0, 60.0);
    EXPECT_LT(a.medianF0, 400.0);
}

TEST(SpeechAnalysis, SilenceIsOnePause) {
    AudioBuffer silence;
    silence.samples.assign(16000 * 2, 0.0f);
    const SpeechAnalysis a = analyseSpeech(silence);
    EXPECT_TRUE(a.syllables.empty());
    EXPECT_TRUE(a.laughs.empty());
    ASSERT_EQ(a.segments.size(), 1u);
    EXPECT_EQ(a.segments[0].kind, "pause");
}

TEST(SpeechConversation, ListenerRespondsToTheRecordingsPauses) {
    SynthConfig config;
    const Conversation& known = knownConversation();
    const Conversation conv = conversationFromSpeech(config, known.speakerAudio, 3);
    EXPECT_EQ(conv.speaker.frames(), known.speaker.frames());
    EXPECT_EQ(conv.speakerAudio.samples.size(), known.speakerAudio.samples.size());
    int pauseOnsets = 0, responses = 0;
    for (const SynthEvent& e : conv.events) {
        if (e.type != "pause_onset")
            continue;
        ++pauseOnsets;
        if (e.response != "none" && !e.response.empty()) {
            ++responses;
            EXPECT_GE(e.responseFrame, e.frame);
        }
    }
    EXPECT_GE(pauseOnsets, 8);
    EXPECT_GT(responses, 0);
    // The speaker's jaw moves with the recording's syllables and rests in its pauses.
    double speaking = 0, quiet = 0;
    int nSpeaking = 0, nQuiet = 0;
    for (const SpeechSegment& s : conv.segments) {
        for (int f = int(s.start * 30) + 3; f < int(s.end * 30) - 3; ++f) {
            const double jaw = conv.speaker.data()(f, kJawOffset);
            if (s.kind == "utterance") {
                speaking += jaw;
                ++nSpeaking;
            } else if (s.kind == "pause") {
                quiet += jaw;
                ++nQuiet;
            }
        }
    }
    ASSERT_GT(nSpeaking, 0);
    ASSERT_GT(nQuiet, 0);
    EXPECT_GT(speaking / nSpeaking, 2.0 * quiet / nQuiet);
    // Deterministic.
    const Conversation again = conversationFromSpeech(config, known.speakerAudio, 3);
    EXPECT_EQ(again.listener.data(), conv.listener.data());
}

TEST(SpeechConversation, WritesTheConversationFiles) {
    const auto dir = test::scratchDir("speech_conversation");
    SynthConfig config;
    ASSERT_TRUE(writeSpeechConversation(config, knownConversation().speakerAudio, "talk.wav", 3,
                                        dir + "/out")
                    .ok());
    for (const char* f : {"speaker.wav", "speaker_motion.npy", "listener_motion.npy",
                          "speaker.json", "listener.json", "events.json", "synth_config.json"})
        EXPECT_TRUE(std::filesystem::exists(dir + "/out/" + f)) << f;
    // The planted listener's config, for `eval`'s Planted policy row.
    uint64_t seed = 0;
    auto written = loadSynthConfig(dir + "/out/synth_config.json", &seed);
    ASSERT_TRUE(written.ok()) << written.error().message;
    EXPECT_EQ(written->toJson(), config.toJson());
    EXPECT_EQ(seed, 3u);
    AudioBuffer empty;
    auto bad = writeSpeechConversation(config, empty, "empty.wav", 3, dir + "/bad");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("empty.wav"), std::string::npos);
}

namespace {

// The known recording as if spoken in a room: a reverberant tail (an exponentially decaying
// noise impulse response of ~0.3 s) and steady background noise about 15 dB below the speech.
AudioBuffer inARoom(const AudioBuffer& dry, uint64_t seed) {
    Rng rng(seed);
    const int rate = dry.sampleRate;
    std::vector<float> impulse(size_t(0.3 * rate));
    impulse[0] = 1.0f;
    for (size_t k = 1; k < impulse.size(); ++k)
        impulse[k] = float(0.08 * rng.normal() * std::exp(-double(k) / (0.06 * rate)));
    AudioBuffer wet;
    wet.sampleRate = rate;
    wet.samples.assign(dry.samples.size(), 0.0f);
    double speechPower = 0;
    int loud = 0;
    for (size_t n = 0; n < dry.samples.size(); ++n) {
        if (dry.samples[n] == 0.0f)
            continue;
        for (size_t k = 0; k < impulse.size() && n + k < wet.samples.size(); k += 2)
            wet.samples[n + k] += dry.samples[n] * impulse[k];
    }
    for (float s : wet.samples)
        if (std::abs(s) > 0.02f) {
            speechPower += double(s) * s;
            ++loud;
        }
    const double noiseRms = std::sqrt(speechPower / std::max(1, loud)) * std::pow(10.0, -15 / 20.0);
    double low = 0;  // a one-pole low-pass: noise that is darker than white, like a room's
    for (float& s : wet.samples) {
        low = 0.9 * low + 0.1 * rng.normal();
        s += float(noiseRms * low / 0.23);
    }
    return wet;
}

}  // namespace

TEST(SpeechAnalysis, FindsThePausesOfARecordingInANoisyRoom) {
    const Conversation& conv = knownConversation();
    const AudioBuffer room = inARoom(conv.speakerAudio, 11);
    const SpeechAnalysis a = analyseSpeech(room);
    std::vector<double> truePauses, foundPauses;
    int laughs = 0;
    for (const SpeechSegment& s : conv.segments) {
        if (s.kind == "pause" && s.start > 0.0 && s.end - s.start >= 0.5)
            truePauses.push_back(s.start);
        laughs += s.kind == "laugh";
    }
    for (const auto& p : a.pauses)
        foundPauses.push_back(p.first);
    ASSERT_GE(truePauses.size(), 6u);
    // The reverberant tail delays the onset a little; the noise must not fill the pauses.
    EXPECT_GE(matched(truePauses, foundPauses, 0.25), int(0.8 * truePauses.size()));
    EXPECT_LE(foundPauses.size(), truePauses.size() * 2 + 3 + size_t(laughs));
}
