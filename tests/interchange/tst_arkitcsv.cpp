// ARKit / Live Link Face CSV: the header, the row layout and timecodes of Live Link Face takes
// (a reference layout written here from the documented format), the documented mapping, and
// the mapping fitted for a face that is not the proxy head.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <regex>
#include <sstream>

#include "core/base/fileio.h"
#include "core/face/flamemodel.h"
#include "core/face/proxyhead.h"
#include "core/interchange/arkitcsv.h"
#include "tests/facetestutil.h"
#include "tests/flametestutil.h"
#include "tests/testutil.h"

namespace ls {
namespace {

// Live Link Face's layout, written out independently of the implementation: the 52 ARKit names
// by face region in the app's column order, then head and eye angles.
std::vector<std::string> referenceColumns() {
    std::vector<std::string> c = {"Timecode", "BlendShapeCount"};
    for (const char* side : {"Left", "Right"})
        for (const char* eye : {"EyeBlink", "EyeLookDown", "EyeLookIn", "EyeLookOut", "EyeLookUp",
                                "EyeSquint", "EyeWide"})
            c.push_back(std::string(eye) + side);
    for (const char* n : {"JawForward", "JawRight", "JawLeft", "JawOpen", "MouthClose",
                          "MouthFunnel", "MouthPucker", "MouthRight", "MouthLeft"})
        c.push_back(n);
    for (const char* pair : {"MouthSmile", "MouthFrown", "MouthDimple", "MouthStretch"}) {
        c.push_back(std::string(pair) + "Left");
        c.push_back(std::string(pair) + "Right");
    }
    for (const char* n : {"MouthRollLower", "MouthRollUpper", "MouthShrugLower", "MouthShrugUpper"})
        c.push_back(n);
    for (const char* pair : {"MouthPress", "MouthLowerDown", "MouthUpperUp", "BrowDown"}) {
        c.push_back(std::string(pair) + "Left");
        c.push_back(std::string(pair) + "Right");
    }
    for (const char* n :
         {"BrowInnerUp", "BrowOuterUpLeft", "BrowOuterUpRight", "CheekPuff", "CheekSquintLeft",
          "CheekSquintRight", "NoseSneerLeft", "NoseSneerRight", "TongueOut"})
        c.push_back(n);
    for (const char* who : {"Head", "LeftEye", "RightEye"})
        for (const char* axis : {"Yaw", "Pitch", "Roll"})
            c.push_back(std::string(who) + axis);
    return c;
}

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ','))
        out.push_back(cell);
    return out;
}

int columnOf(const std::string& name) {
    const std::vector<std::string> c = referenceColumns();
    return int(std::find(c.begin(), c.end(), name) - c.begin());
}

TEST(LiveLinkCsv, HeaderIsLiveLinkFacesLayout) {
    const std::vector<std::string> ref = referenceColumns();
    ASSERT_EQ(ref.size(), 2u + 52u + 9u);
    EXPECT_EQ(split(liveLinkFaceHeader()), ref);
}

TEST(LiveLinkCsv, TimecodesCountFramesWithinTheSecond) {
    EXPECT_EQ(liveLinkTimecode(0, 30), "00:00:00:00.000");
    EXPECT_EQ(liveLinkTimecode(29, 30), "00:00:00:29.000");
    EXPECT_EQ(liveLinkTimecode(45, 30), "00:00:01:15.000");
    EXPECT_EQ(liveLinkTimecode(30 * 3661 + 7, 30), "01:01:01:07.000");
    EXPECT_EQ(liveLinkTimecode(119, 60), "00:00:01:59.000");
    // A take at 25 fps re-timed nowhere: frame 26 is the second frame of second 1.
    EXPECT_EQ(liveLinkTimecode(26, 25), "00:00:01:01.000");
}

TEST(LiveLinkCsv, RowsFollowTheDocumentedMapping) {
    const ProxyHead face;
    MotionSequence m(40);
    for (int t = 0; t < 40; ++t) {
        m.data()(t, 1) = t == 10 ? 1.5f : t == 11 ? 0.75f : t == 12 ? -2.0f : 0.0f;  // smile
        m.data()(t, 2) = t == 20 ? 0.6f : 0.0f;                                      // brow
        m.data()(t, 3) = t == 21 ? 3.0f : 0.0f;  // blink, past closed: clamped
        m.data()(t, 4) = t == 22 ? 0.4f : 0.0f;  // lip press
        m.data()(t, kJawOffset) = t == 30 ? 0.175f : 0.0f;
        m.data()(t, kRotationOffset) = 0.01f * float(t);  // a nod down
    }
    const std::string dir = test::scratchDir("arkit-rows");
    ASSERT_TRUE(writeLiveLinkCsv(dir + "/take.csv", m, face).ok());
    auto text = readFileText(dir + "/take.csv");
    ASSERT_TRUE(text.ok());
    std::stringstream lines(*text);
    std::string line;
    std::getline(lines, line);
    EXPECT_EQ(split(line), referenceColumns());
    std::vector<std::vector<std::string>> rows;
    while (std::getline(lines, line))
        rows.push_back(split(line));
    ASSERT_EQ(rows.size(), 40u);
    const std::regex timecode(R"(\d\d:\d\d:\d\d:\d\d\.\d\d\d)");
    for (size_t t = 0; t < rows.size(); ++t) {
        ASSERT_EQ(rows[t].size(), 63u) << "row " << t;
        EXPECT_TRUE(std::regex_match(rows[t][0], timecode)) << rows[t][0];
        EXPECT_EQ(rows[t][0], liveLinkTimecode(int(t), 30));
        EXPECT_EQ(rows[t][1], "61");
        for (int c = 2; c < 54; ++c) {
            const double v = std::stod(rows[t][size_t(c)]);
            EXPECT_GE(v, 0.0);
            EXPECT_LE(v, 1.0);
        }
    }
    auto at = [&](int t, const char* name) {
        return std::stod(rows[size_t(t)][size_t(columnOf(name))]);
    };
    EXPECT_DOUBLE_EQ(at(10, "MouthSmileLeft"), 1.0);
    EXPECT_DOUBLE_EQ(at(10, "MouthSmileRight"), 1.0);
    EXPECT_DOUBLE_EQ(at(11, "MouthSmileLeft"), 0.5);
    EXPECT_DOUBLE_EQ(at(12, "MouthSmileLeft"), 0.0);
    EXPECT_DOUBLE_EQ(at(12, "MouthFrownRight"), 1.0);
    EXPECT_DOUBLE_EQ(at(20, "BrowInnerUp"), 0.5);
    EXPECT_DOUBLE_EQ(at(20, "BrowOuterUpLeft"), 0.5);
    EXPECT_DOUBLE_EQ(at(21, "EyeBlinkLeft"), 1.0);
    EXPECT_NEAR(at(22, "MouthPressRight"), 0.4, 1e-6);
    EXPECT_NEAR(at(30, "JawOpen"), 0.5, 1e-6);
    EXPECT_DOUBLE_EQ(at(5, "TongueOut"), 0.0);
    EXPECT_NEAR(at(25, "HeadPitch"), 0.25, 1e-5);
    EXPECT_NEAR(at(25, "HeadYaw"), 0.0, 1e-6);
    EXPECT_DOUBLE_EQ(at(25, "LeftEyeYaw"), 0.0);
}

TEST(LiveLinkCsv, MappingForAnotherFaceIsFittedOnItsLandmarks) {
    // A face that is not the proxy head by type gets a mapping fitted on the landmarks; for the
    // proxy's own geometry the fit gives back the identity on its five semantic components.
    const ProxyHead proxyFace;
    auto fitted = arkitMappingFor(test::Renamed(proxyFace));
    ASSERT_TRUE(fitted.ok()) << fitted.error().message;
    EXPECT_TRUE(fitted->fitted);
    for (int s = 0; s < 5; ++s)
        for (int k = 0; k < 5; ++k)
            EXPECT_NEAR(fitted->semantic(s, k), s == k ? 1.0 : 0.0, 1e-6) << s << "," << k;
    EXPECT_GT(fitted->landmarkR2, 0.0);
    EXPECT_LE(fitted->landmarkR2, 1.0);

    auto proxy = arkitMappingFor(ProxyHead());
    ASSERT_TRUE(proxy.ok());
    EXPECT_FALSE(proxy->fitted);

    // The tiny FLAME file has no landmark embedding: a named error.
    auto flame = FlameModel::fromArchive(test::tinyFlame(), "tiny.npz");
    ASSERT_TRUE(flame.ok());
    auto none = arkitMappingFor(**flame);
    ASSERT_FALSE(none.ok());
    EXPECT_EQ(none.error().code, ErrorCode::NotFound);
    EXPECT_NE(none.error().message.find("landmark"), std::string::npos);
}

TEST(LiveLinkCsv, BadInputIsANamedError) {
    const ProxyHead face;
    MotionSequence m(3);
    m.data()(1, kJawOffset) = std::nanf("");
    const std::string dir = test::scratchDir("arkit-bad");
    Status s = writeLiveLinkCsv(dir + "/nan.csv", m, face);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("nan.csv"), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(dir + "/nan.csv"));
    EXPECT_FALSE(writeLiveLinkCsv(dir + "/empty.csv", MotionSequence(), face).ok());
}

}  // namespace
}  // namespace ls
