#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "core/base/fileio.h"
#include "core/base/npyarray.h"
#include "core/base/npz.h"
#include "tests/testutil.h"

using namespace ls;

namespace {

// Builds a .npy file by hand: magic, version 1.0, the given header and payload.
std::vector<uint8_t> handMade(const std::string& dict, const std::vector<uint8_t>& payload,
                              uint8_t major = 1) {
    std::string header = dict;
    const size_t prefix = major == 1 ? 10 : 12;
    while ((prefix + header.size() + 1) % 64)
        header.push_back(' ');
    header.push_back('\n');
    std::vector<uint8_t> out = {0x93, 'N', 'U', 'M', 'P', 'Y', major, 0};
    const uint32_t len = uint32_t(header.size());
    for (size_t i = 0; i < (major == 1 ? 2u : 4u); ++i)
        out.push_back(uint8_t(len >> (8 * i)));
    out.insert(out.end(), header.begin(), header.end());
    out.insert(out.end(), payload.begin(), payload.end());
    return out;
}

template <typename T>
std::vector<uint8_t> bytesOf(const std::vector<T>& v, bool bigEndian = false) {
    std::vector<uint8_t> b(v.size() * sizeof(T));
    std::memcpy(b.data(), v.data(), b.size());
    if (bigEndian)
        for (size_t i = 0; i < v.size(); ++i)
            std::reverse(b.begin() + i * sizeof(T), b.begin() + (i + 1) * sizeof(T));
    return b;
}

Result<NpyArray> parse(const std::vector<uint8_t>& bytes) {
    return parseNpy(bytes.data(), bytes.size(), "x.npy");
}

}  // namespace

TEST(Npy, Float32RoundTrip) {
    std::vector<float> v(2 * 3 * 4);
    for (size_t i = 0; i < v.size(); ++i)
        v[i] = float(i) * 0.25f - 3.0f;
    const NpyArray a = NpyArray::fromFloats({2, 3, 4}, v);
    const auto bytes = serializeNpy(a);
    ASSERT_EQ((bytes.size() - (bytes.size() - v.size() * 4)) % 1, 0u);
    auto back = parse(bytes);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->shape, (std::vector<size_t>{2, 3, 4}));
    EXPECT_EQ(back->dtype, DType::Float32);
    EXPECT_EQ(*back->toFloats(), v);
    // The data start is 64-byte aligned, as numpy writes it.
    EXPECT_EQ((bytes.size() - v.size() * 4) % 64, 0u);
}

TEST(Npy, ReadsBigEndianFloat64AndInts) {
    const std::vector<double> d = {1.5, -2.25, 1e300};
    auto a = parse(
        handMade("{'descr': '>f8', 'fortran_order': False, 'shape': (3,), }", bytesOf(d, true)));
    ASSERT_TRUE(a.ok()) << a.error().message;
    EXPECT_EQ(*a->toDoubles(), d);
    const std::vector<int16_t> s = {-1, 300, 7, 8};
    auto b = parse(
        handMade("{'descr': '>i2', 'fortran_order': False, 'shape': (2, 2), }", bytesOf(s, true)));
    ASSERT_TRUE(b.ok()) << b.error().message;
    EXPECT_EQ(*b->toInt64s(), (std::vector<int64_t>{-1, 300, 7, 8}));
    const std::vector<int64_t> l = {5, -6};
    auto c =
        parse(handMade("{'descr': '<i8', 'fortran_order': False, 'shape': (2,), }", bytesOf(l)));
    ASSERT_TRUE(c.ok());
    EXPECT_EQ(*c->toInt64s(), l);
}

TEST(Npy, FortranOrderIsConvertedToC) {
    // A 2x3 matrix [[1,2,3],[4,5,6]] stored column-major: 1 4 2 5 3 6.
    const std::vector<float> f = {1, 4, 2, 5, 3, 6};
    auto a =
        parse(handMade("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 3), }", bytesOf(f)));
    ASSERT_TRUE(a.ok()) << a.error().message;
    EXPECT_EQ(*a->toFloats(), (std::vector<float>{1, 2, 3, 4, 5, 6}));
}

TEST(Npy, Version2Header) {
    const std::vector<float> f = {1, 2};
    auto a =
        parse(handMade("{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }", bytesOf(f), 2));
    ASSERT_TRUE(a.ok()) << a.error().message;
    EXPECT_EQ(*a->toFloats(), f);
}

TEST(Npy, UnicodeStringArrays) {
    const NpyArray a = NpyArray::fromStrings({2, 2}, {"video/a.mp4", "crop", "", "caf\xC3\xA9"});
    auto back = parse(serializeNpy(a));
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->dtype, DType::Unicode);
    EXPECT_EQ(back->strings, a.strings);
    EXPECT_EQ(back->unicodeChars, 11u);
    // Big-endian UCS-4 as well.
    std::vector<uint8_t> payload = {0, 0, 0, 'h', 0, 0, 0, 'i'};
    auto be = parse(handMade("{'descr': '>U2', 'fortran_order': False, 'shape': (1,), }", payload));
    ASSERT_TRUE(be.ok()) << be.error().message;
    EXPECT_EQ(be->strings[0], "hi");
    EXPECT_FALSE(be->toFloats().ok());
}

TEST(Npy, BadInputsGiveNamedErrors) {
    const std::vector<float> f = {1, 2, 3, 4};
    const auto good =
        handMade("{'descr': '<f4', 'fortran_order': False, 'shape': (4,), }", bytesOf(f));
    struct Case {
        const char* what;
        std::vector<uint8_t> bytes;
        ErrorCode code;
        const char* needle;
    };
    std::vector<uint8_t> badMagic = good;
    badMagic[1] = 'X';
    std::vector<uint8_t> truncated(good.begin(), good.end() - 3);
    std::vector<uint8_t> trailing = good;
    trailing.push_back(0);
    std::vector<uint8_t> headerCut(good.begin(), good.begin() + 30);
    const Case cases[] = {
        {"empty", {}, ErrorCode::Format, "bad magic"},
        {"bad magic", badMagic, ErrorCode::Format, "bad magic"},
        {"truncated payload", truncated, ErrorCode::Format, "truncated"},
        {"trailing bytes", trailing, ErrorCode::Format, "trailing"},
        {"header cut", headerCut, ErrorCode::Format, "truncated"},
        {"header lies",
         handMade("{'descr': '<f4', 'fortran_order': False, 'shape': (5,), }", bytesOf(f)),
         ErrorCode::Format, "promises"},
        {"huge shape",
         handMade("{'descr': '<f4', 'fortran_order': False, 'shape': (100000, 100000, 100000), }",
                  bytesOf(f)),
         ErrorCode::Shape, "shape"},
        {"overflowing shape",
         handMade("{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999999999999999,), }",
                  bytesOf(f)),
         ErrorCode::Format, "overflow"},
        {"object dtype",
         handMade("{'descr': '|O', 'fortran_order': False, 'shape': (4,), }", bytesOf(f)),
         ErrorCode::Unsupported, "dtype"},
        {"complex dtype",
         handMade("{'descr': '<c8', 'fortran_order': False, 'shape': (2,), }", bytesOf(f)),
         ErrorCode::Unsupported, "dtype"},
        {"structured dtype",
         handMade("{'descr': [('a', '<f4')], 'fortran_order': False, 'shape': (4,), }", bytesOf(f)),
         ErrorCode::Format, "header"},
        {"missing shape", handMade("{'descr': '<f4', 'fortran_order': False, }", bytesOf(f)),
         ErrorCode::Format, "shape"},
        {"garbage header", handMade("hello", bytesOf(f)), ErrorCode::Format, "header"},
    };
    for (const Case& c : cases) {
        auto r = parse(c.bytes);
        ASSERT_FALSE(r.ok()) << c.what;
        EXPECT_EQ(r.error().code, c.code) << c.what << ": " << r.error().message;
        EXPECT_NE(r.error().message.find("x.npy"), std::string::npos) << c.what;
        EXPECT_NE(r.error().message.find(c.needle), std::string::npos)
            << c.what << ": " << r.error().message;
    }
}

TEST(Npy, FileRoundTripAndMissingFile) {
    const std::string dir = test::scratchDir("npy_file");
    const std::string path = dir + "/a.npy";
    ASSERT_TRUE(writeNpy(path, NpyArray::fromInt64s({3}, {1, 2, 3})).ok());
    auto a = readNpy(path);
    ASSERT_TRUE(a.ok());
    EXPECT_EQ(*a->toInt64s(), (std::vector<int64_t>{1, 2, 3}));
    auto missing = readNpy(dir + "/nope.npy");
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().code, ErrorCode::Io);
    EXPECT_NE(missing.error().message.find("nope.npy"), std::string::npos);
}

TEST(Npz, RoundTripIsByteIdenticalAndChecksMembers) {
    const std::string dir = test::scratchDir("npz");
    NpzArchive arrays;
    arrays["body_mean_X"] = NpyArray::fromFloats({1, 56}, std::vector<float>(56, 0.5f));
    arrays["names"] = NpyArray::fromStrings({2}, {"a", "bc"});
    ASSERT_TRUE(writeNpz(dir + "/a.npz", arrays).ok());
    ASSERT_TRUE(writeNpz(dir + "/b.npz", arrays).ok());
    EXPECT_EQ(*readFileBytes(dir + "/a.npz"), *readFileBytes(dir + "/b.npz"));
    auto back = readNpz(dir + "/a.npz");
    ASSERT_TRUE(back.ok()) << back.error().message;
    ASSERT_EQ(back->size(), 2u);
    EXPECT_EQ(*back->at("body_mean_X").toFloats(), std::vector<float>(56, 0.5f));
    EXPECT_EQ(back->at("names").strings, (std::vector<std::string>{"a", "bc"}));

    const auto bytes = *readFileBytes(dir + "/a.npz");
    std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(bytes.size() / 2));
    auto truncated = parseNpz(cut.data(), cut.size(), "cut.npz");
    ASSERT_FALSE(truncated.ok());
    EXPECT_NE(truncated.error().message.find("cut.npz"), std::string::npos);
    const std::vector<uint8_t> garbage(100, 0x42);
    EXPECT_FALSE(parseNpz(garbage.data(), garbage.size(), "g.npz").ok());
    auto missing = readNpz(dir + "/missing.npz");
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().code, ErrorCode::Io);
}
