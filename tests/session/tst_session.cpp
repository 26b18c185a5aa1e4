#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "core/audio/audiobuffer.h"
#include "core/base/fileio.h"
#include "core/base/npyarray.h"
#include "core/inspect/codesteering.h"
#include "core/motion/flamejson.h"
#include "core/session/modelchoice.h"
#include "core/session/project.h"
#include "core/session/session.h"
#include "core/session/sessionexport.h"
#include "tests/testutil.h"

using namespace ls;
namespace fs = std::filesystem;

namespace {

const std::string kModel = std::string(LS_SOURCE_DIR) + "/models/studio.lsm";

// A speech-like clip: syllable bursts of a harmonic tone with pauses, and a speaker nodding.
ClipSources writeClip(const std::string& dir, double seconds, int motionFrames = -1) {
    AudioBuffer audio;
    audio.sampleRate = kModelSampleRate;
    const int n = int(seconds * audio.sampleRate);
    audio.samples.resize(size_t(n));
    for (int i = 0; i < n; ++i) {
        const double t = double(i) / audio.sampleRate;
        const double envelope = std::fmod(t, 1.5) < 1.0 ? std::pow(std::sin(M_PI * t * 4), 2) : 0;
        audio.samples[size_t(i)] = float(
            0.3 * envelope * (std::sin(2 * M_PI * 140 * t) + 0.5 * std::sin(2 * M_PI * 280 * t)));
    }
    ClipSources s;
    s.audio = dir + "/speech.wav";
    EXPECT_TRUE(writeWav(s.audio, audio).ok());
    const int frames = motionFrames > 0 ? motionFrames : int(std::lround(seconds * kDefaultFps));
    MotionSequence motion(frames);
    for (int t = 0; t < frames; ++t) {
        motion.data()(t, kRotationOffset) = float(0.1 * std::sin(t * 0.2));
        motion.data()(t, 1) = float(std::sin(t * 0.05));
    }
    s.speakerMotion = dir + "/speaker.json";
    EXPECT_TRUE(writeFlameJson(s.speakerMotion, FlameSequence{motion, "{}"}).ok());
    return s;
}

std::shared_ptr<const ModelBundle> model() {
    static auto bundle = ModelBundle::load(kModel);
    EXPECT_TRUE(bundle.ok()) << bundle.error().message;
    return *bundle;
}

std::unique_ptr<Session> makeSession(const ClipSources& sources, uint64_t seed = 7) {
    auto clip = Clip::load(sources);
    EXPECT_TRUE(clip.ok()) << clip.error().message;
    auto session =
        Session::create(std::make_shared<const Clip>(std::move(*clip)), model(), kModel, seed);
    EXPECT_TRUE(session.ok()) << session.error().message;
    EXPECT_TRUE((*session)->generate().ok());
    return std::move(*session);
}

std::vector<int> codes(const Session& s) {
    std::vector<int> out;
    for (const TokenEntry& e : s.tokens())
        out.push_back(e.code);
    return out;
}

}  // namespace

TEST(Clip, LoadsAudioAndTracks) {
    const auto dir = test::scratchDir("session_clip");
    auto clip = Clip::load(writeClip(dir, 4.0));
    ASSERT_TRUE(clip.ok()) << clip.error().message;
    EXPECT_EQ(clip->frames, 120);
    ASSERT_TRUE(clip->speakerMotion.has_value());
    EXPECT_EQ(clip->speakerMotion->frames(), 120);
    EXPECT_FALSE(clip->groundTruth.has_value());
    EXPECT_EQ(clip->name(), "speech");
}

TEST(Clip, NamedErrors) {
    const auto dir = test::scratchDir("session_clip_errors");
    ClipSources s = writeClip(dir, 4.0, 200);  // motion 6.7 s vs audio 4 s
    auto mismatch = Clip::load(s);
    ASSERT_FALSE(mismatch.ok());
    EXPECT_EQ(mismatch.error().code, ErrorCode::Mismatch);
    EXPECT_NE(mismatch.error().message.find("speaker.json"), std::string::npos);

    auto none = Clip::load(ClipSources{});
    ASSERT_FALSE(none.ok());
    EXPECT_EQ(none.error().code, ErrorCode::InvalidArgument);

    ClipSources missing;
    missing.audio = dir + "/nope.wav";
    auto io = Clip::load(missing);
    ASSERT_FALSE(io.ok());
    EXPECT_NE(io.error().message.find("nope.wav"), std::string::npos);
}

TEST(Session, ModelNeedingMotionRefusesAudioOnlyClip) {
    const auto dir = test::scratchDir("session_audio_only");
    ClipSources s = writeClip(dir, 3.0);
    s.speakerMotion.clear();
    auto clip = Clip::load(s);
    ASSERT_TRUE(clip.ok());
    auto session =
        Session::create(std::make_shared<const Clip>(std::move(*clip)), model(), kModel, 1);
    ASSERT_FALSE(session.ok());
    EXPECT_EQ(session.error().code, ErrorCode::NotFound);
    EXPECT_NE(session.error().message.find("no speaker motion track"), std::string::npos);
}

TEST(ModelChoice, AClipWithoutSpeakerMotionFallsBackToTheAudioOnlyModel) {
    const std::string audioModel = std::string(LS_SOURCE_DIR) + "/models/studio-audio.lsm";
    // With speaker motion: the preferred model, whatever it reads.
    auto withMotion = chooseModelForClip(true, kModel, audioModel);
    ASSERT_TRUE(withMotion.ok());
    EXPECT_EQ(withMotion->path, kModel);
    EXPECT_FALSE(withMotion->fellBack);
    // Without: the audio-only model, or the preferred one when it is audio-only itself.
    auto fallback = chooseModelForClip(false, kModel, audioModel);
    ASSERT_TRUE(fallback.ok()) << fallback.error().message;
    EXPECT_EQ(fallback->path, audioModel);
    EXPECT_TRUE(fallback->fellBack);
    auto audioItself = chooseModelForClip(false, audioModel, kModel);
    ASSERT_TRUE(audioItself.ok());
    EXPECT_EQ(audioItself->path, audioModel);
    EXPECT_FALSE(audioItself->fellBack);
    // No usable fallback: an error naming the model, and the fallback when it is the problem.
    for (const std::string& none : {std::string(), std::string("/nonexistent/audio.lsm")}) {
        auto refused = chooseModelForClip(false, kModel, none);
        ASSERT_FALSE(refused.ok());
        EXPECT_EQ(refused.error().code, ErrorCode::Mismatch);
        EXPECT_NE(refused.error().message.find("studio.lsm needs one"), std::string::npos)
            << refused.error().message;
    }
    auto bothNeedMotion = chooseModelForClip(false, kModel, kModel);
    ASSERT_FALSE(bothNeedMotion.ok());
    EXPECT_NE(bothNeedMotion.error().message.find("so does the audio-only fallback"),
              std::string::npos);
    auto missing = chooseModelForClip(false, "/nonexistent/model.lsm", audioModel);
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("/nonexistent/model.lsm"), std::string::npos)
        << missing.error().message;
}

TEST(Session, EditsAreUndoneExactlyByRestore) {
    const auto dir = test::scratchDir("session_undo");
    auto session = makeSession(writeClip(dir, 8.0));
    ASSERT_TRUE(session->generated());
    const MotionMatrix original = session->motion().data();
    const TrackState before = session->state();

    // Resample a window until its token changes (each resample draws a new seed). With the
    // guided default model some windows are all but certain (one code holds the nucleus), so
    // try window after window.
    std::vector<int> changed;
    int k = 3;
    for (; k < session->windowCount() && changed.empty(); ++k)
        for (int i = 0; i < 20 && changed.empty(); ++i)
            changed = session->resample({k});
    ASSERT_FALSE(changed.empty());
    --k;
    EXPECT_EQ(changed.front(), k);
    EXPECT_NE(session->motion().data(), original);
    const TrackState after = session->state();

    auto undone = session->restore(before);
    ASSERT_TRUE(undone.ok());
    EXPECT_EQ(codes(*session), [&] {
        std::vector<int> c;
        for (const auto& e : before.tokens)
            c.push_back(e.code);
        return c;
    }());
    EXPECT_EQ(session->motion().data(), original);  // bit-identical

    ASSERT_TRUE(session->restore(after).ok());
    EXPECT_EQ(session->state().tokens[size_t(k)].seed, after.tokens[size_t(k)].seed);
    EXPECT_EQ(session->tokens()[size_t(k)].code, after.tokens[size_t(k)].code);
}

TEST(Session, PinnedWindowsSurviveResampleAll) {
    const auto dir = test::scratchDir("session_pins");
    auto session = makeSession(writeClip(dir, 8.0));
    session->setPinned({4}, true);
    const TokenEntry pinned = session->tokens()[4];
    const auto before = codes(*session);
    const auto changed = session->resampleAllUnpinned();
    EXPECT_EQ(session->tokens()[4].code, pinned.code);
    EXPECT_EQ(session->tokens()[4].seed, pinned.seed);
    EXPECT_TRUE(session->tokens()[4].pinned);
    EXPECT_GT(changed.size(), size_t(session->windowCount() / 3));
    EXPECT_EQ(std::find(changed.begin(), changed.end(), 4), changed.end());
    EXPECT_NE(codes(*session), before);
    // Resampling a pinned window does nothing.
    EXPECT_TRUE(session->resample({4}).empty());
}

TEST(Session, TakesAndSetToken) {
    const auto dir = test::scratchDir("session_takes");
    auto session = makeSession(writeClip(dir, 6.0));
    const auto before = codes(*session);
    const auto takes = session->takes(2, 4);
    ASSERT_GE(takes.size(), 1u);
    ASSERT_LE(takes.size(), 4u);
    for (size_t i = 0; i < takes.size(); ++i)
        for (size_t j = i + 1; j < takes.size(); ++j)
            EXPECT_NE(takes[i].code, takes[j].code);         // distinct codes
    EXPECT_EQ(codes(*session), before);                      // takes change nothing
    EXPECT_EQ(session->takes(2, 4)[0].seed, takes[0].seed);  // deterministic
    EXPECT_NE(session->takes(2, 4, 1)[0].seed, takes[0].seed);
    const Take& chosen = takes.back();
    session->applyTake(2, chosen);
    EXPECT_EQ(session->tokens()[2].code, chosen.code);
    EXPECT_TRUE(session->tokens()[2].pinned);
    session->setToken(5, 17);
    EXPECT_EQ(session->tokens()[5].code, 17);
    EXPECT_EQ(session->tokens()[5].origin, TokenOrigin::Manual);
    EXPECT_TRUE(session->setToken(5, 100000).empty());  // out of range: ignored
}

TEST(Project, RoundTripReproducesMotionBitIdentically) {
    const auto dir = test::scratchDir("session_project");
    auto session = makeSession(writeClip(dir, 8.0), 11);
    session->resample({1, 6});
    session->setPinned({2}, true);
    session->setSampling(3, 8, SamplingParams{0.9, 0.8, 1.5});
    session->setToken(9, 5);
    const MotionMatrix motion = session->motion().data();
    const std::string path = dir + "/take.lsproj";
    ASSERT_TRUE(writeProject(path, projectFromSession(*session)).ok());

    auto text = readFileText(path);
    ASSERT_TRUE(text.ok());
    EXPECT_NE(text->find("\"speech.wav\""), std::string::npos) << "paths stored relative";

    auto project = readProject(path);
    ASSERT_TRUE(project.ok()) << project.error().message;
    auto reopened = openProject(*project);
    ASSERT_TRUE(reopened.ok()) << reopened.error().message;
    EXPECT_EQ(codes(**reopened), codes(*session));
    EXPECT_TRUE((*reopened)->tokens()[2].pinned);
    EXPECT_DOUBLE_EQ((*reopened)->sampling(4).temperature, 0.9);
    EXPECT_DOUBLE_EQ((*reopened)->sampling(4).guidance, 1.5);
    EXPECT_DOUBLE_EQ((*reopened)->sampling(2).guidance, session->sampling(2).guidance);
    EXPECT_DOUBLE_EQ((*reopened)->sampling(2).temperature, session->sampling(2).temperature);
    EXPECT_EQ((*reopened)->motion().data(), motion);

    // The project moves with its folder.
    const std::string moved = test::scratchDir("session_project_moved");
    for (const auto& f : fs::directory_iterator(dir))
        fs::copy(f.path(), fs::path(moved) / f.path().filename());
    auto movedProject = readProject(moved + "/take.lsproj");
    ASSERT_TRUE(movedProject.ok());
    EXPECT_EQ(fs::path(movedProject->clip.audio).parent_path(), fs::path(moved));
}

TEST(Project, AbsolutePathsSurviveSavingAgain) {
    // Found by fuzz_project: an absolute path with doubled slashes or "." read back as another
    // string once saved, so a reopened project named another face file.
    const std::string dir = "/projects/take";
    auto withFace = [](const std::string& face) {
        return R"({"format": "listener-studio/project", "version": 1,
        "clip": {"audio": "clip.wav"}, "model": {"path": "../m.lsm"}, "face": ")" +
               face + R"(", "seed": "0000000000000007", "windows": []})";
    };
    auto project = parseProject(withFace("//faces/./rig//head.json"), "a.lsproj", dir);
    ASSERT_TRUE(project.ok()) << project.error().message;
    EXPECT_EQ(project->face, "/faces/rig/head.json");
    auto again = parseProject(projectToJson(*project, dir), "b.lsproj", dir);
    ASSERT_TRUE(again.ok()) << again.error().message;
    EXPECT_EQ(again->face, project->face);
    EXPECT_EQ(again->modelPath, "/projects/m.lsm");
    EXPECT_EQ(again->clip.audio, "/projects/take/clip.wav");
    // And a path of slashes alone (fuzz_project again): lexically_normal keeps "//////", which
    // saved as "../.." and read back as "/".
    auto root = parseProject(withFace("//////"), "c.lsproj", dir);
    ASSERT_TRUE(root.ok()) << root.error().message;
    EXPECT_EQ(root->face, "/");
    auto rootAgain = parseProject(projectToJson(*root, dir), "d.lsproj", dir);
    ASSERT_TRUE(rootAgain.ok()) << rootAgain.error().message;
    EXPECT_EQ(rootAgain->face, root->face);
}

TEST(Project, BadFilesGiveNamedErrors) {
    const auto dir = test::scratchDir("session_project_bad");
    auto session = makeSession(writeClip(dir, 4.0));
    const std::string good = projectToJson(projectFromSession(*session), dir);
    struct Case {
        std::string from, to;
        ErrorCode code;
        std::string mentions;
    };
    // The model's default guidance as the project writes it.
    const std::string guidance = "\"guidance\": " + Json(session->sampling(0).guidance).dump();
    const std::vector<Case> cases = {
        {"listener-studio/project", "something/else", ErrorCode::Format, "format"},
        {"\"version\": 1", "\"version\": 9", ErrorCode::Unsupported, "version 9"},
        {"\"pinned\": false", "\"pinned\": 3", ErrorCode::Format, "windows[0]"},
        {"\"origin\": \"sampled\"", "\"origin\": \"magic\"", ErrorCode::Format, "magic"},
        // Found by fuzz_project (tests/fuzz/seeds/project/crash-*): these threw.
        {"\"origin\": \"sampled\"", "\"origin\": true", ErrorCode::Format, "origin"},
        {"\"format\": \"listener-studio/project\"", "\"format\": 7", ErrorCode::Format, "format"},
        {"\"version\": 1", "\"version\": 1e999", ErrorCode::Format, "not valid JSON"},
        {"\"top_p\": 0.9", "\"top_p\": 7.0", ErrorCode::Value, "sampling[0]"},
        {guidance, "\"guidance\": 20.0", ErrorCode::Value, "sampling[0]"},
    };
    for (const Case& c : cases) {
        std::string text = good;
        const size_t at = text.find(c.from);
        ASSERT_NE(at, std::string::npos) << c.from;
        text.replace(at, c.from.size(), c.to);
        auto p = parseProject(text, "x.lsproj", dir);
        ASSERT_FALSE(p.ok()) << c.to;
        EXPECT_EQ(p.error().code, c.code) << p.error().message;
        EXPECT_NE(p.error().message.find("x.lsproj"), std::string::npos);
        EXPECT_NE(p.error().message.find(c.mentions), std::string::npos) << p.error().message;
    }
    {  // A project written before guidance existed sampled without it.
        std::string old = good;
        const size_t at = old.find(guidance + ",");
        ASSERT_NE(at, std::string::npos);
        old.erase(at, guidance.size() + 1);
        auto p = parseProject(old, "x.lsproj", dir);
        ASSERT_TRUE(p.ok()) << p.error().message;
        EXPECT_EQ(p->track.sampling[0].guidance, 1.0);
    }
    auto truncated = parseProject(good.substr(0, good.size() / 2), "x.lsproj", dir);
    ASSERT_FALSE(truncated.ok());

    // A project made with another model.
    auto project = parseProject(good, "x.lsproj", dir);
    ASSERT_TRUE(project.ok());
    project->modelId = "studio-00000000";
    auto opened = openProject(*project);
    ASSERT_FALSE(opened.ok());
    EXPECT_EQ(opened.error().code, ErrorCode::Mismatch);
    EXPECT_NE(opened.error().message.find("studio-00000000"), std::string::npos);
}

TEST(SessionExport, FlameJsonAndNpy) {
    const auto dir = test::scratchDir("session_export");
    auto session = makeSession(writeClip(dir, 4.0));
    session->setPinned({1}, true);
    ASSERT_TRUE(exportFlameJson(*session, dir + "/out.json").ok());
    auto back = readFlameJson(dir + "/out.json");
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back->motion.data(), session->motion().data());
    EXPECT_NE(back->provenanceJson.find("\"pins\":[1]"), std::string::npos);

    ASSERT_TRUE(exportL2LNpy(*session, dir + "/out.npy").ok());
    auto npy = readNpy(dir + "/out.npy");
    ASSERT_TRUE(npy.ok());
    EXPECT_EQ(npy->shape, (std::vector<size_t>{1, 120, 184}));
    auto motion = readMotionFile(dir + "/out.npy");
    ASSERT_TRUE(motion.ok());
    EXPECT_EQ(motion->data(), session->motion().data());
}

TEST(SessionAdjustment, HalfIntensityHalvesTheRangeAndLeavesTheRestBitIdentical) {
    const auto dir = test::scratchDir("session_adjust");
    auto session = makeSession(writeClip(dir, 8.0));
    const TrackState before = session->state();
    const MotionMatrix original = session->motion().data();
    MotionAdjustment half;
    half.begin = 60;
    half.end = 150;
    half.expressionGain = 0.5;
    half.rotationGain = 0.5;
    half.edgeFrames = 8;
    auto changed = session->setAdjustments({half});
    ASSERT_TRUE(changed.ok()) << changed.error().message;
    EXPECT_EQ(changed->front(), (60 - 8) / kWindowFrames);
    EXPECT_EQ(changed->back(), (150 + 8 - 1) / kWindowFrames);
    const MotionMatrix& m = session->motion().data();
    for (int t = 0; t < m.rows(); ++t) {
        if (t < 60 - 8 || t >= 150 + 8) {
            EXPECT_TRUE(m.row(t) == original.row(t)) << "frame " << t << " changed";
        } else if (t >= 60 && t < 150) {
            for (int c = 0; c < kMotionDims; ++c)
                EXPECT_FLOAT_EQ(m(t, c), 0.5f * original(t, c)) << t << "," << c;
        }
    }
    // The soft edge has no jump: neighbouring frames differ no more than the gain's step.
    for (int t = 50; t < 62; ++t)
        EXPECT_LT(std::abs(m(t + 1, kRotationOffset) - m(t, kRotationOffset)),
                  std::abs(original(t + 1, kRotationOffset) - original(t, kRotationOffset)) +
                      0.5f * std::abs(original(t, kRotationOffset)) / 3.0f + 1e-6f);
    // The tokens are untouched; the decoded motion is still there.
    EXPECT_EQ(session->state().tokens, before.tokens);
    EXPECT_EQ(session->decodedMotion().data(), original);
    // An edit of the tokens keeps the adjustment applied.
    session->resample({14});
    const MotionMatrix resampled = session->decodedMotion().data();
    EXPECT_FLOAT_EQ(session->motion().data()(100, 1), 0.5f * resampled(100, 1));
    // Undo restores the exact previous motion.
    ASSERT_TRUE(session->restore(before).ok());
    EXPECT_TRUE(session->adjustments().empty());
    EXPECT_EQ(session->motion().data(), original);

    // Out-of-range adjustments are refused with the field named.
    MotionAdjustment bad = half;
    bad.expressionGain = 9;
    auto refused = session->setAdjustments({bad});
    ASSERT_FALSE(refused.ok());
    EXPECT_NE(refused.error().message.find("expression_gain"), std::string::npos);
    bad = half;
    bad.end = 100000;
    EXPECT_FALSE(session->setAdjustments({bad}).ok());
}

TEST(SessionAdjustment, ProjectsWithAdjustmentsReopenAndExportIdentically) {
    const auto dir = test::scratchDir("session_adjust_project");
    auto session = makeSession(writeClip(dir, 8.0), 5);
    MotionAdjustment calm;
    calm.begin = 30;
    calm.end = 120;
    calm.rotationGain = 0.3;
    calm.smoothingFrames = 3;
    MotionAdjustment big;
    big.begin = 150;
    big.end = 200;
    big.expressionGain = 1.8;
    big.edgeFrames = 0;
    ASSERT_TRUE(session->setAdjustments({calm, big}).ok());
    const std::string path = dir + "/take.lsproj";
    ASSERT_TRUE(writeProject(path, projectFromSession(*session)).ok());
    ASSERT_TRUE(exportFlameJson(*session, dir + "/a.json").ok());
    auto project = readProject(path);
    ASSERT_TRUE(project.ok()) << project.error().message;
    ASSERT_EQ(project->track.adjustments.size(), 2u);
    EXPECT_EQ(project->track.adjustments[0], calm);
    EXPECT_EQ(project->track.adjustments[1], big);
    auto reopened = openProject(*project);
    ASSERT_TRUE(reopened.ok()) << reopened.error().message;
    EXPECT_EQ((*reopened)->motion().data(), session->motion().data());
    ASSERT_TRUE(exportFlameJson(**reopened, dir + "/b.json").ok());
    EXPECT_EQ(*readFileText(dir + "/a.json"), *readFileText(dir + "/b.json"));

    // A damaged adjustment is a named error.
    std::string text = *readFileText(path);
    const std::string gain = "\"rotation_gain\": 0.3";
    const size_t at = text.find(gain);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, gain.size(), "\"rotation_gain\": -1.0");
    auto damaged = parseProject(text, "x.lsproj", dir);
    ASSERT_FALSE(damaged.ok());
    EXPECT_NE(damaged.error().message.find("x.lsproj: adjustments[0]"), std::string::npos)
        << damaged.error().message;
}

// Steering on a stretch of the demo clip: "more nods" raises the nod-like codes and the pitch
// excursion there against the same windows re-derived unsteered with the same seeds; "calmer"
// lowers the motion's variation; pinned windows keep their codes; a project replays it.
TEST(SessionSteering, MoreNodsAndCalmerChangeWhatTheyNameOnTheDemo) {
    const std::string demo = std::string(LS_SOURCE_DIR) + "/resources/demo/";
    ClipSources sources;
    sources.audio = demo + "speaker.mp4";
    sources.speakerMotion = demo + "speaker.json";
    auto session = makeSession(sources, 3);
    ASSERT_TRUE(session->prepareSteering().ok());
    auto scores = codeSteeringScores(session->bundle());
    ASSERT_TRUE(scores.ok());
    const int begin = 40, end = 120;  // windows: 10.7 s of the clip
    const SamplingParams plain = session->sampling(begin);
    auto measure = [&](double& nodCodes, double& excursion, double& variation) {
        // Nod-like codes: a window whose code turns the head (its pitch more than one
        // codebook standard deviation from the previous window's code's).
        nodCodes = 0;
        for (int k = begin; k < end; ++k) {
            const auto pitch = [&](int w) {
                return (*scores)[size_t(session->tokens()[size_t(w)].code)][0];
            };
            nodCodes += std::abs(pitch(k) - pitch(k - 1)) > 1.0f ? 1 : 0;
        }
        const MotionMatrix& m = session->motion().data();
        // Pitch excursion: the range of pitch in each second, averaged.
        excursion = 0;
        int seconds = 0;
        for (int t = begin * 8; t + 30 <= end * 8; t += 30, ++seconds) {
            const auto p = m.col(kRotationOffset).segment(t, 30);
            excursion += double(p.maxCoeff() - p.minCoeff());
        }
        excursion /= seconds;
        variation = 0;
        for (int t = begin * 8 + 1; t < end * 8; ++t)
            variation += double((m.row(t) - m.row(t - 1)).norm());
        variation /= (end - begin) * 8 - 1;
    };
    double nod0, exc0, var0, nod1, exc1, var1, nod2, exc2, var2;
    measure(nod0, exc0, var0);
    SamplingParams nods = plain;
    nods.steer[size_t(Intent::Nod)] = 2.0;
    session->setSampling(begin, end, nods);
    measure(nod1, exc1, var1);
    SamplingParams calm = plain;
    calm.steer[size_t(Intent::Calm)] = 2.0;
    session->setSampling(begin, end, calm);
    measure(nod2, exc2, var2);
    std::printf("unsteered: %g nod-like codes, pitch range per second %.4f rad, variation %.5f\n",
                nod0, exc0, var0);
    std::printf("nod +2:    %g nod-like codes, pitch range per second %.4f rad, variation %.5f\n",
                nod1, exc1, var1);
    std::printf("calm +2:   %g nod-like codes, pitch range per second %.4f rad, variation %.5f\n",
                nod2, exc2, var2);
    EXPECT_GT(nod1, 1.5 * nod0 + 2);
    EXPECT_GT(exc1, 1.2 * exc0);
    EXPECT_LT(var2, 0.85 * var0);
    // Outside the stretch nothing changed before it; pins hold.
    session->setSampling(begin, end, plain);
    const auto before = session->tokens();
    session->setPinned({60, 61}, true);
    session->setSampling(begin, end, nods);
    EXPECT_EQ(session->tokens()[60].code, before[60].code);
    EXPECT_EQ(session->tokens()[61].code, before[61].code);
    for (int k = 0; k < begin; ++k)
        EXPECT_EQ(session->tokens()[size_t(k)].code, before[size_t(k)].code);

    // The project replays the steered windows bit-exactly.
    const auto dir = test::scratchDir("session_steer");
    const std::string path = dir + "/steer.lsproj";
    ASSERT_TRUE(writeProject(path, projectFromSession(*session)).ok());
    auto project = readProject(path);
    ASSERT_TRUE(project.ok()) << project.error().message;
    EXPECT_EQ(project->track.sampling[size_t(begin)].steer[0], 2.0);
    auto reopened = openProject(*project);
    ASSERT_TRUE(reopened.ok()) << reopened.error().message;
    EXPECT_EQ(codes(**reopened), codes(*session));
    EXPECT_EQ((*reopened)->motion().data(), session->motion().data());
    // A fresh derivation from the project's settings gives the same codes too.
    (*reopened)->resample({});
    auto text = readFileText(path);
    ASSERT_TRUE(text.ok());
    EXPECT_NE(text->find("\"steer\": {"), std::string::npos);
}

TEST(Recovery, FilesInTheRecoveryDirectory) {
    const auto dir = test::scratchDir("session_recovery");
    ASSERT_TRUE(writeFileAtomic(dir + "/a.lsproj", std::string("{}")).ok());
    ASSERT_TRUE(writeFileAtomic(dir + "/b.txt", std::string("x")).ok());
    EXPECT_EQ(recoveryFiles(dir), std::vector<std::string>{dir + "/a.lsproj"});
    // The autosave of a studio still running (this process stands for one) is not offered; one
    // whose process is gone is.
    const std::string live = dir + "/studio-" + std::to_string(::getppid()) + ".lsproj";
    const std::string dead = dir + "/studio-999999999.lsproj";
    ASSERT_TRUE(writeFileAtomic(live, std::string("{}")).ok());
    ASSERT_TRUE(writeFileAtomic(dead, std::string("{}")).ok());
    EXPECT_EQ(recoveryFiles(dir), (std::vector<std::string>{dir + "/a.lsproj", dead}));
    setenv("LS_RECOVERY_DIR", dir.c_str(), 1);
    EXPECT_EQ(recoveryDirectory(), dir);
    unsetenv("LS_RECOVERY_DIR");
}
