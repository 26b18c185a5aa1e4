// The catalogue of malformed inputs (issue 17): each case writes one broken file, runs the
// listener-cli command that reads it, and checks that the command stops with a non-zero exit,
// within a time limit, with a message naming the file and the problem, and without leaving an
// output file. One table; one ctest entry per case.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "core/audio/audiobuffer.h"
#include "core/base/fileio.h"
#include "core/base/json.h"
#include "core/base/npyarray.h"
#include "core/base/npz.h"
#include "core/motion/flamejson.h"
#include "tests/cliprocess.h"
#include "tests/flametestutil.h"
#include "tests/testutil.h"

namespace ls {
namespace {

namespace fs = std::filesystem;

const std::string kModel = LS_SOURCE_DIR "/models/studio.lsm";
const std::string kAudioModel = LS_SOURCE_DIR "/models/studio-audio.lsm";
constexpr double kSeconds = 3.0;

using test::CliRun;
using test::runCli;

// --- valid inputs, then the ways each can be broken ---------------------------------------

AudioBuffer speechLike(double seconds) {
    AudioBuffer a;
    a.samples.resize(size_t(seconds * a.sampleRate));
    for (size_t i = 0; i < a.samples.size(); ++i) {
        const double t = double(i) / a.sampleRate;
        const double gate = std::fmod(t, 1.0) < 0.7 ? 1.0 : 0.0;
        a.samples[i] =
            float(0.3 * gate * std::sin(2 * M_PI * 180 * t) * std::sin(2 * M_PI * 3 * t));
    }
    return a;
}

void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}

std::string bytesOf(const std::string& path) {
    auto text = readFileText(path);
    return text.ok() ? *text : std::string();
}

void writeGoodWav(const std::string& path) {
    ASSERT_TRUE(writeWav(path, speechLike(kSeconds)).ok());
}

FlameSequence goodMotion(int frames = int(kSeconds * 30), double fps = 30) {
    FlameSequence s;
    s.motion = MotionSequence(frames, fps);
    for (int t = 0; t < frames; ++t)
        s.motion.data()(t, kRotationOffset) = float(0.05 * std::sin(0.2 * t));
    return s;
}

void writeGoodMotion(const std::string& path) {
    ASSERT_TRUE(writeFlameJson(path, goodMotion()).ok());
}

// The FLAME JSON of a good motion with one edit to its parsed form.
void writeEditedMotion(const std::string& path, const std::function<void(Json&)>& edit) {
    auto j = parseJson(toFlameJson(goodMotion()), "motion");
    ASSERT_TRUE(j.ok());
    edit(*j);
    writeBytes(path, j->dump());
}

// A WAV header over `data` with the given format fields.
std::string wavBytes(int format, int channels, int rate, int bits, const std::string& data,
                     uint32_t declaredData) {
    auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
    auto u16 = [](uint16_t v) { return std::string(reinterpret_cast<const char*>(&v), 2); };
    const int block = channels * bits / 8;
    std::string fmt = u16(uint16_t(format)) + u16(uint16_t(channels)) + u32(uint32_t(rate)) +
                      u32(uint32_t(rate * block)) + u16(uint16_t(block)) + u16(uint16_t(bits));
    std::string body = "WAVEfmt " + u32(16) + fmt + "data" + u32(declaredData) + data;
    return "RIFF" + u32(uint32_t(body.size())) + body;
}

// The shipped audio-only bundle with one edit of its archive.
void writeEditedBundle(const std::string& path, const std::function<void(NpzArchive&)>& edit) {
    auto archive = readNpz(kAudioModel);
    ASSERT_TRUE(archive.ok()) << archive.error().message;
    edit(*archive);
    ASSERT_TRUE(writeNpz(path, *archive).ok());
}

void editBundleMeta(NpzArchive& a, const std::function<void(Json&)>& edit) {
    auto meta = parseJson(a["meta"].strings.at(0), "meta");
    ASSERT_TRUE(meta.ok());
    edit(*meta);
    a["meta"] = NpyArray::fromStrings({1}, {meta->dump()});
}

std::string firstMember(const NpzArchive& a, const std::string& prefix) {
    for (const auto& [name, array] : a)
        if (name.rfind(prefix, 0) == 0 && array.dtype == DType::Float32 && array.elementCount() > 1)
            return name;
    return {};
}

// --- the table -----------------------------------------------------------------------------

struct Case {
    const char* name;
    // Writes the broken file(s) into `dir` and returns the command's arguments; `out` is the
    // output the command would write.
    std::function<std::vector<std::string>(const std::string& dir, const std::string& out)> setup;
    const char* file;                  // the file the message must name (a name inside `dir`)
    const char* problem;               // text the message must contain
    const char* output = "take.json";  // what the command would write, in dir/out
};

std::vector<std::string> generateWith(const std::string& dir, const std::string& out,
                                      const std::string& audio, const std::string& motion,
                                      const std::string& model = kModel) {
    std::vector<std::string> args = {"generate", "-m", model, "-a", audio, "-o", out};
    if (!motion.empty()) {
        args.push_back("--speaker-motion");
        args.push_back(motion);
    }
    (void)dir;
    return args;
}

// generate with a broken audio file (and a good speaker motion).
Case audioCase(const char* name, const char* file, const char* problem,
               std::function<void(const std::string&)> write) {
    return {name,
            [file, write](const std::string& dir, const std::string& out) {
                write(dir + "/" + file);
                writeGoodMotion(dir + "/speaker.json");
                return generateWith(dir, out, dir + "/" + file, dir + "/speaker.json");
            },
            file, problem};
}

// generate with a broken speaker motion (and good audio).
Case motionCase(const char* name, const char* file, const char* problem,
                std::function<void(const std::string&)> write) {
    return {name,
            [file, write](const std::string& dir, const std::string& out) {
                writeGoodWav(dir + "/speech.wav");
                write(dir + "/" + file);
                return generateWith(dir, out, dir + "/speech.wav", dir + "/" + file);
            },
            file, problem};
}

// generate with a broken model bundle (audio-only, so no speaker motion is needed).
Case bundleCase(const char* name, const char* problem,
                std::function<void(const std::string&)> write) {
    return {name,
            [write](const std::string& dir, const std::string& out) {
                writeGoodWav(dir + "/speech.wav");
                write(dir + "/model.lsm");
                return generateWith(dir, out, dir + "/speech.wav", "", dir + "/model.lsm");
            },
            "model.lsm", problem};
}

// synth with a broken config.
Case synthCase(const char* name, const char* problem, const std::string& text) {
    return {name,
            [text](const std::string& dir, const std::string& out) {
                writeBytes(dir + "/synth.json", text);
                return std::vector<std::string>{"synth", "-c", dir + "/synth.json", "-o", out};
            },
            "synth.json", problem, "corpus"};
}

// train with a broken model config (it must stop before reading any data).
Case configCase(const char* name, const char* problem, const std::string& text) {
    return {name,
            [text](const std::string& dir, const std::string& out) {
                writeBytes(dir + "/model.json", text);
                fs::create_directories(dir + "/data");
                return std::vector<std::string>{
                    "train", "-c", dir + "/model.json", "-d", dir + "/data", "-o", out};
            },
            "model.json", problem, "model.lsm"};
}

// render with a broken face model.
Case faceCase(const char* name, const char* problem, std::function<void(NpzArchive&)> edit) {
    return {name,
            [edit](const std::string& dir, const std::string& out) {
                NpzArchive face = test::tinyFlame();
                edit(face);
                EXPECT_TRUE(writeNpz(dir + "/face.npz", face).ok());
                writeGoodMotion(dir + "/listener.json");
                return std::vector<std::string>{"render", "--motion",        dir + "/listener.json",
                                                "--face", dir + "/face.npz", "-o",
                                                out};
            },
            "face.npz", problem, "listener.mp4"};
}

std::vector<Case> catalogue() {
    std::vector<Case> c;
    // Audio (WAV through FFmpeg, MP4).
    c.push_back(audioCase("WavTruncatedHeader", "speech.wav", "speech.wav", [](auto p) {
        writeGoodWav(p);
        writeBytes(p, bytesOf(p).substr(0, 30));
    }));
    c.push_back(audioCase("WavHugeDeclaredData", "speech.wav", "speech.wav", [](auto p) {
        writeBytes(p, wavBytes(1, 1, 16000, 16, std::string(64, '\1'), 0xFFFFFFF0u));
    }));
    // A 10-hour recording (a sparse file: 1.1 GB of silence that takes no disk): refused up
    // front, never decoded.
    c.push_back(audioCase("TenHourAudio", "speech.wav", "clips up to 3:00:00", [](auto p) {
        const std::string head = wavBytes(1, 1, 16000, 16, "", 36000u * 32000u);
        writeBytes(p, head);
        std::filesystem::resize_file(p, head.size() + 36000ull * 32000ull);
    }));
    c.push_back(audioCase("WavUnknownEncoding", "speech.wav", "speech.wav", [](auto p) {
        writeBytes(p, wavBytes(0x1234, 1, 16000, 16, std::string(3200, '\1'), 3200));
    }));
    c.push_back(audioCase("WavZeroChannels", "speech.wav", "speech.wav", [](auto p) {
        writeBytes(p, wavBytes(1, 0, 16000, 16, std::string(3200, '\1'), 3200));
    }));
    c.push_back(audioCase("WavZeroSampleRate", "speech.wav", "speech.wav", [](auto p) {
        writeBytes(p, wavBytes(1, 1, 0, 16, std::string(3200, '\1'), 3200));
    }));
    c.push_back(audioCase("WavZeroLengthAudio", "speech.wav", "speech.wav",
                          [](auto p) { writeBytes(p, wavBytes(1, 1, 16000, 16, "", 0)); }));
    c.push_back(
        audioCase("EmptyAudioFile", "speech.wav", "speech.wav", [](auto p) { writeBytes(p, ""); }));
    c.push_back(audioCase("RandomBytesNamedMp4", "talk.mp4", "talk.mp4", [](auto p) {
        std::string noise(20000, '\0');
        for (size_t i = 0; i < noise.size(); ++i)
            noise[i] = char((i * 2654435761u) >> 13);
        writeBytes(p, noise);
    }));
    c.push_back(audioCase("TruncatedMp4", "talk.mp4", "talk.mp4", [](auto p) {
        writeBytes(p, bytesOf(LS_SOURCE_DIR "/resources/demo/speaker.mp4").substr(0, 3000));
    }));
    c.push_back(audioCase("VideoWithNoAudioStream", "silent.mp4", "audio", [](auto p) {
        const std::string cmd =
            "ffmpeg -loglevel error -y -f lavfi -i color=c=gray:s=64x64:d=3 "
            "-an -c:v libx264 -pix_fmt yuv420p '" +
            p + "'";
        ASSERT_EQ(std::system(cmd.c_str()), 0);
    }));
    c.push_back(audioCase("MissingAudioFile", "absent.wav", "absent.wav", [](auto) {}));

    // Speaker motion (FLAME JSON, .npy).
    c.push_back(motionCase("MotionTruncatedJson", "speaker.json", "not valid JSON", [](auto p) {
        writeGoodMotion(p);
        const std::string text = bytesOf(p);
        writeBytes(p, text.substr(0, text.size() / 2));
    }));
    c.push_back(motionCase("MotionFpsOfWrongType", "speaker.json", "fps", [](auto p) {
        writeEditedMotion(p, [](Json& j) { j["fps"] = "thirty"; });
    }));
    c.push_back(motionCase("MotionShortRows", "speaker.json", "expression", [](auto p) {
        writeEditedMotion(p, [](Json& j) { j["expression"][1].erase(0); });
    }));
    c.push_back(motionCase("MotionAbsurdFrameCount", "speaker.json", "frames", [](auto p) {
        writeEditedMotion(p, [](Json& j) { j["frames"] = 2000000000; });
    }));
    c.push_back(motionCase("MotionNegativeFrameCount", "speaker.json", "frames", [](auto p) {
        writeEditedMotion(p, [](Json& j) { j["frames"] = -5; });
    }));
    c.push_back(motionCase("MotionOverflowingNumber", "speaker.json", "speaker.json", [](auto p) {
        writeGoodMotion(p);
        std::string text = bytesOf(p);
        const size_t at = text.find("\"global_orient\": [\n    [") + 24;
        text.insert(at, "1e999, ");
        writeBytes(p, text);
    }));
    c.push_back(motionCase("MotionNaNAsString", "speaker.json", "jaw_pose", [](auto p) {
        writeEditedMotion(p, [](Json& j) { j["jaw_pose"][0][0] = "NaN"; });
    }));
    c.push_back(motionCase("MotionVersion2", "speaker.json", "version", [](auto p) {
        writeEditedMotion(p, [](Json& j) { j["version"] = 2; });
    }));
    c.push_back(motionCase("MotionOtherFormat", "speaker.json", "format", [](auto p) {
        writeEditedMotion(p, [](Json& j) { j["format"] = "bvh"; });
    }));
    c.push_back(motionCase("MotionNotAnObject", "speaker.json", "expected a JSON object",
                           [](auto p) { writeBytes(p, "[1, 2, 3]"); }));
    c.push_back(
        motionCase("MotionTrackOfAnotherFrameRate", "speaker.json", "must agree", [](auto p) {
            // 90 frames at 60 fps: 1.5 s against 3 s of audio.
            ASSERT_TRUE(writeFlameJson(p, goodMotion(90, 60)).ok());
        }));
    c.push_back(motionCase("MotionNpyWrongShape", "speaker.npy", "speaker.npy", [](auto p) {
        ASSERT_TRUE(writeNpy(p, NpyArray::fromFloats({90, 10}, std::vector<float>(900, 0.f))).ok());
    }));
    c.push_back(motionCase("MotionNpyWithNaN", "speaker.npy", "speaker.npy", [](auto p) {
        std::vector<float> v(size_t(90 * 56), 0.f);
        v[100] = std::numeric_limits<float>::quiet_NaN();
        ASSERT_TRUE(writeNpy(p, NpyArray::fromFloats({90, 56}, v)).ok());
    }));
    c.push_back(motionCase("MotionNpyTruncated", "speaker.npy", "speaker.npy", [](auto p) {
        ASSERT_TRUE(writeNpy(p, NpyArray::fromFloats({90, 56}, std::vector<float>(90 * 56))).ok());
        writeBytes(p, bytesOf(p).substr(0, 500));
    }));
    c.push_back({"AudioMotionModelWithoutSpeakerMotion",
                 [](const std::string& dir, const std::string& out) {
                     writeGoodWav(dir + "/speech.wav");
                     return generateWith(dir, out, dir + "/speech.wav", "");
                 },
                 "studio.lsm", "speaker"});

    // Model bundles.
    c.push_back(bundleCase("BundleTruncated", "model.lsm",
                           [](auto p) { writeBytes(p, bytesOf(kAudioModel).substr(0, 100000)); }));
    c.push_back(bundleCase("BundleFlippedByte", "model.lsm", [](auto p) {
        std::string bytes = bytesOf(kAudioModel);
        bytes[bytes.size() / 2] = char(bytes[bytes.size() / 2] ^ 0x40);
        writeBytes(p, bytes);
    }));
    c.push_back(bundleCase("BundleRandomBytes", "model.lsm",
                           [](auto p) { writeBytes(p, std::string(5000, '\x5a')); }));
    c.push_back(bundleCase("BundleIsAFaceModel", "not a model bundle",
                           [](auto p) { ASSERT_TRUE(writeNpz(p, test::tinyFlame()).ok()); }));
    c.push_back(bundleCase("BundleOfAnotherVersion", "version", [](auto p) {
        writeEditedBundle(
            p, [](NpzArchive& a) { editBundleMeta(a, [](Json& m) { m["version"] = 99; }); });
    }));
    c.push_back(bundleCase("BundleTensorOfWrongShape", "shape", [](auto p) {
        writeEditedBundle(p, [](NpzArchive& a) {
            a[firstMember(a, "predictor/")] = NpyArray::fromFloats({2}, {0.f, 0.f});
        });
    }));
    c.push_back(bundleCase("BundleTensorMissing", "missing", [](auto p) {
        writeEditedBundle(p, [](NpzArchive& a) { a.erase(firstMember(a, "vq/")); });
    }));
    c.push_back(bundleCase("BundleConfigOfAnotherArchitecture", "shape", [](auto p) {
        writeEditedBundle(p, [](NpzArchive& a) {
            editBundleMeta(a, [](Json& m) { m["config"]["vq"]["hidden"] = 48; });
        });
    }));
    c.push_back(bundleCase("BundlePredictorOfAnotherCodebook", "model.lsm", [](auto p) {
        writeEditedBundle(p, [](NpzArchive& a) {
            editBundleMeta(a, [](Json& m) { m["predictor_paired_with"] = "0123456789abcdef"; });
        });
    }));
    c.push_back(bundleCase("BundleMetaNotJson", "meta", [](auto p) {
        writeEditedBundle(
            p, [](NpzArchive& a) { a["meta"] = NpyArray::fromStrings({1}, {"{\"format\": "}); });
    }));
    c.push_back(bundleCase("BundleWeightsWithNaN", "model.lsm", [](auto p) {
        writeEditedBundle(p, [](NpzArchive& a) {
            NpyArray& w = a[firstMember(a, "predictor/")];
            std::vector<float> v = w.toFloats().value();
            v[0] = std::numeric_limits<float>::quiet_NaN();
            w = NpyArray::fromFloats(w.shape, v);
        });
    }));

    // Synth configs.
    c.push_back(
        synthCase("SynthConfigUnknownKey", "conversation_secs", R"({"conversation_secs": 5})"));
    c.push_back(synthCase("SynthConfigWrongType", "fps", R"({"fps": "thirty"})"));
    c.push_back(synthCase("SynthConfigOutOfRange", "fps", R"({"fps": 0})"));
    c.push_back(synthCase("SynthConfigNotJson", "not valid JSON", "{\"fps\": 30,"));
    c.push_back(synthCase("SynthConfigFormatOfWrongType", "synth.json", R"({"format": 3})"));
    c.push_back(synthCase("SynthCorpusConfigWithoutConfig", "config",
                          R"({"format": "ls-synth-config", "seed": 1})"));

    // Model configs.
    c.push_back(configCase("ModelConfigUnknownKey", "hiddn", R"({"vq": {"hiddn": 64}})"));
    c.push_back(configCase("ModelConfigWrongType", "hidden", R"({"vq": {"hidden": "big"}})"));
    c.push_back(configCase("ModelConfigHugeValue", "hidden", R"({"vq": {"hidden": 1000000000}})"));
    c.push_back(
        configCase("ModelConfigZeroCodebook", "codebook_size", R"({"vq": {"codebook_size": 0}})"));
    c.push_back(configCase("ModelConfigUnknownBase", "base", R"({"base": "huge"})"));
    c.push_back(configCase("ModelConfigNotAnObject", "model.json", "[]"));

    // Face models.
    c.push_back(
        faceCase("FaceMissingKey", "shapedirs", [](NpzArchive& a) { a.erase("shapedirs"); }));
    c.push_back(faceCase("FaceWrongShape", "v_template", [](NpzArchive& a) {
        a["v_template"] = NpyArray::fromFloats({3, 2}, std::vector<float>(6, 0.f));
    }));
    c.push_back(faceCase("FaceTriangleOutOfRange", "f", [](NpzArchive& a) {
        a["f"] = NpyArray::fromInt64s({1, 3}, {0, 1, 999});
    }));
    return c;
}

void PrintTo(const Case& c, std::ostream* os) {
    *os << c.name;
}

class Malformed : public ::testing::TestWithParam<Case> {};

TEST_P(Malformed, StopsWithAnErrorNamingTheFileAndLeavesNoOutput) {
    const Case& c = GetParam();
    const std::string dir = test::scratchDir(std::string("malformed_") + c.name);
    fs::create_directories(dir + "/out");
    const std::vector<std::string> args = c.setup(dir, dir + "/out/" + c.output);
    if (HasFatalFailure())
        return;
    const CliRun run = runCli(args, dir + "/log.txt");
    ASSERT_FALSE(run.timedOut) << "hung: " << run.output;
    ASSERT_TRUE(run.exited) << "crashed: " << run.output;
    EXPECT_NE(run.code, 0) << run.output;
    EXPECT_NE(run.output.find(c.file), std::string::npos)
        << "the message does not name " << c.file << ":\n"
        << run.output;
    EXPECT_NE(run.output.find(c.problem), std::string::npos)
        << "the message does not say '" << c.problem << "':\n"
        << run.output;
    std::vector<std::string> left;
    for (const auto& entry : fs::directory_iterator(dir + "/out"))
        left.push_back(entry.path().filename().string());
    EXPECT_TRUE(left.empty()) << "left an output: " << left.front();
}

INSTANTIATE_TEST_SUITE_P(Catalogue, Malformed, ::testing::ValuesIn(catalogue()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                             return std::string(info.param.name);
                         });

TEST(MalformedCatalogue, HasAtLeastFortyCases) {
    EXPECT_GE(catalogue().size(), 40u);
}

}  // namespace
}  // namespace ls
