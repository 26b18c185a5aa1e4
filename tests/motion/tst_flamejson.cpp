#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>

#include "core/base/fileio.h"
#include "core/base/json.h"
#include "core/base/npyarray.h"
#include "core/base/rng.h"
#include "core/motion/flamejson.h"
#include "tests/testutil.h"

using namespace ls;

namespace {
MotionSequence randomMotion(int frames, uint64_t seed) {
    Rng rng(seed);
    MotionSequence m(frames, 30.0);
    for (int t = 0; t < frames; ++t)
        for (int c = 0; c < kMotionDims; ++c) {
            // Mix of magnitudes, including tiny and awkward values.
            const double scale = std::pow(10.0, rng.uniformInt(-8, 2));
            m.data()(t, c) = float(rng.normal() * scale);
        }
    return m;
}
}  // namespace

TEST(FlameJson, ExportImportIsExact) {
    FlameSequence seq{randomMotion(120, 9), R"({"model":"studio-v1","seed":7,"tokens":[3,17]})"};
    const std::string dir = test::scratchDir("flamejson");
    ASSERT_TRUE(writeFlameJson(dir + "/take.json", seq).ok());
    auto back = readFlameJson(dir + "/take.json");
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->motion.frames(), 120);
    EXPECT_EQ(back->motion.fps(), 30.0);
    EXPECT_EQ(std::memcmp(back->motion.data().data(), seq.motion.data().data(),
                          120 * kMotionDims * sizeof(float)),
              0);
    EXPECT_EQ(Json::parse(back->provenanceJson)["seed"], 7);
    // Re-exporting gives the same text.
    EXPECT_EQ(toFlameJson(*back), *readFileText(dir + "/take.json"));
    const Json doc = Json::parse(*readFileText(dir + "/take.json"));
    EXPECT_EQ(doc["expression"][0].size(), 50u);
    EXPECT_EQ(doc["jaw_pose"][5][2].get<float>(), seq.motion.data()(5, kJawOffset + 2));
    EXPECT_EQ(doc["global_orient"][5][0].get<float>(), seq.motion.data()(5, kRotationOffset));
}

TEST(FlameJson, EmptySequenceRoundTrips) {
    auto back = parseFlameJson(toFlameJson(FlameSequence{MotionSequence(0, 25.0)}), "e.json");
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->motion.frames(), 0);
    EXPECT_EQ(back->motion.fps(), 25.0);
}

TEST(FlameJson, MalformedFilesGetNamedErrors) {
    const std::string good = toFlameJson(FlameSequence{randomMotion(2, 1)});
    auto mutate = [&](const std::function<void(Json&)>& f) {
        Json doc = Json::parse(good);
        f(doc);
        return doc.dump();
    };
    struct Case {
        const char* what;
        std::string text;
        ErrorCode code;
        const char* needle;
    };
    const Case cases[] = {
        {"not json", "{\"fps\": 30", ErrorCode::Format, "not valid JSON"},
        {"array", "[1,2]", ErrorCode::Format, "expected a JSON object"},
        {"unknown version", mutate([](Json& d) { d["version"] = 2; }), ErrorCode::Unsupported,
         "'version'"},
        {"missing fps", mutate([](Json& d) { d.erase("fps"); }), ErrorCode::NotFound, "'fps'"},
        {"zero fps", mutate([](Json& d) { d["fps"] = 0; }), ErrorCode::Value, "'fps'"},
        {"lengths differ", mutate([](Json& d) { d["jaw_pose"].erase(1); }), ErrorCode::Mismatch,
         "'jaw_pose'"},
        {"wrong width", mutate([](Json& d) { d["expression"][1].erase(0); }), ErrorCode::Shape,
         "'expression'"},
        {"NaN", mutate([](Json& d) { d["global_orient"][0][1] = nullptr; }), ErrorCode::Value,
         "'global_orient'"},
        {"string value", mutate([](Json& d) { d["global_orient"][0][1] = "x"; }), ErrorCode::Format,
         "column 1"},
        {"wrong format", mutate([](Json& d) { d["format"] = "smplx"; }), ErrorCode::Format,
         "'format'"},
        {"fractional frames", mutate([](Json& d) { d["frames"] = 1.5; }), ErrorCode::Value,
         "'frames'"},
        // Found by fuzz_flame_json: 'frames' alone once sized a 10 GB allocation.
        {"huge frames, no rows", mutate([](Json& d) {
             d["frames"] = 44444441;
             d.erase("expression");
         }),
         ErrorCode::NotFound, "'expression'"},
        {"huge frames, short rows", mutate([](Json& d) { d["frames"] = 99999999; }),
         ErrorCode::Mismatch, "'expression'"},
    };
    for (const Case& c : cases) {
        auto r = parseFlameJson(c.text, "take.json");
        ASSERT_FALSE(r.ok()) << c.what;
        EXPECT_EQ(r.error().code, c.code) << c.what << ": " << r.error().message;
        EXPECT_EQ(r.error().message.rfind("take.json", 0), 0u) << c.what;
        EXPECT_NE(r.error().message.find(c.needle), std::string::npos)
            << c.what << ": " << r.error().message;
    }
}

TEST(FlameJson, ExportRefusesNaN) {
    FlameSequence seq{randomMotion(3, 2)};
    seq.motion.data()(1, 3) = std::nanf("");
    const std::string dir = test::scratchDir("flamejson_nan");
    auto s = writeFlameJson(dir + "/x.json", seq);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, ErrorCode::Value);
    EXPECT_FALSE(std::filesystem::exists(dir + "/x.json"));
}

TEST(MotionFile, ReadsNpyLayoutsAndJson) {
    const std::string dir = test::scratchDir("motionfile");
    const MotionSequence m = randomMotion(4, 3);
    std::vector<float> wide(4 * 184, 0.0f);
    for (int t = 0; t < 4; ++t)
        for (int c = 0; c < 56; ++c)
            wide[size_t(t * 184 + c)] = m.data()(t, c);
    ASSERT_TRUE(writeNpy(dir + "/a.npy", NpyArray::fromFloats({1, 4, 184}, wide)).ok());
    auto a = readMotionFile(dir + "/a.npy");
    ASSERT_TRUE(a.ok()) << a.error().message;
    EXPECT_EQ(a->data(), m.data());
    ASSERT_TRUE(
        writeNpy(dir + "/b.npy", NpyArray::fromFloats({4, 7}, std::vector<float>(28))).ok());
    auto b = readMotionFile(dir + "/b.npy");
    ASSERT_FALSE(b.ok());
    EXPECT_EQ(b.error().code, ErrorCode::Shape);
    EXPECT_FALSE(readMotionFile(dir + "/c.txt").ok());
}
