#include <gtest/gtest.h>

#include <malloc.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include "core/base/cpuset.h"
#include "core/base/fileio.h"
#include "core/base/json.h"
#include "core/base/memorytuning.h"
#include "core/base/progress.h"
#include "core/base/result.h"
#include "core/base/rng.h"
#include "tests/testutil.h"

using namespace ls;

namespace {
Result<int> half(int x) {
    if (x % 2)
        return makeError(ErrorCode::Value, "odd: " + std::to_string(x));
    return x / 2;
}
Result<int> quarter(int x) {
    LS_ASSIGN_OR_RETURN(int h, half(x));
    return half(h);
}
}  // namespace

TEST(Result, ValuesErrorsAndPropagation) {
    EXPECT_EQ(*quarter(8), 2);
    auto r = quarter(6);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::Value);
    EXPECT_EQ(r.error().message, "odd: 3");
    EXPECT_THROW((void)r.value(), std::logic_error);
    EXPECT_EQ(r.error().withContext("file.npy").describe(), "value error: file.npy: odd: 3");
    Status s;
    EXPECT_TRUE(s.ok());
}

TEST(CpuSet, EachLocalRankGetsItsOwnSliceWhenTheyFit) {
    const std::vector<int> cpus{0, 1, 4, 5};  // a cpuset with holes
    EXPECT_EQ(cpuSliceOfRank(cpus, 2, 1, 0), (std::vector<int>{0}));
    EXPECT_EQ(cpuSliceOfRank(cpus, 2, 1, 1), (std::vector<int>{1}));
    EXPECT_EQ(cpuSliceOfRank(cpus, 2, 2, 1), (std::vector<int>{4, 5}));
    EXPECT_EQ(cpuSliceOfRank(cpus, 1, 4, 0), cpus);
    EXPECT_TRUE(cpuSliceOfRank(cpus, 3, 2, 0).empty());  // 6 threads on 4 CPUs: not bound
    EXPECT_TRUE(cpuSliceOfRank(cpus, 2, 1, 2).empty());  // no such rank
    EXPECT_TRUE(cpuSliceOfRank({}, 1, 1, 0).empty());
    EXPECT_TRUE(bindToCpus({}) == false);

    // This process: binding to the first allowed CPU takes, and the mask can be given back.
    const std::vector<int> mine = allowedCpus();
    ASSERT_FALSE(mine.empty());
    ASSERT_TRUE(bindToCpus({mine.front()}));
    EXPECT_EQ(allowedCpus(), (std::vector<int>{mine.front()}));
    ASSERT_TRUE(bindToCpus(mine));
    EXPECT_EQ(allowedCpus(), mine);
}

TEST(Rng, DeterministicAndWellSpread) {
    Rng a(42), b(42), c(43);
    for (int i = 0; i < 100; ++i) {
        const uint64_t x = a.nextU64();
        EXPECT_EQ(x, b.nextU64());
        (void)c;
    }
    Rng d(1);
    double sum = 0, sumSq = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        const double v = d.normal();
        sum += v;
        sumSq += v * v;
    }
    EXPECT_NEAR(sum / n, 0.0, 0.05);
    EXPECT_NEAR(sumSq / n, 1.0, 0.05);
    std::set<int64_t> seen;
    for (int i = 0; i < 1000; ++i) {
        const int64_t v = d.uniformInt(3, 7);
        ASSERT_GE(v, 3);
        ASSERT_LE(v, 7);
        seen.insert(v);
    }
    EXPECT_EQ(seen.size(), 5u);
    EXPECT_NE(mixSeed(1, 2), mixSeed(2, 1));
}

TEST(Progress, CallbackSubProgressAndCancel) {
    int64_t lastDone = -1, lastTotal = -1;
    CallbackProgress p([&](int64_t done, int64_t total, std::string_view) {
        lastDone = done;
        lastTotal = total;
    });
    SubProgress sub(p, 50, 50, 100);
    sub.update(5, 10, "half");
    EXPECT_EQ(lastDone, 75);
    EXPECT_EQ(lastTotal, 100);
    EXPECT_FALSE(sub.isCancelled());
    p.cancel();
    EXPECT_TRUE(sub.isCancelled());
    EXPECT_FALSE(nullProgress().isCancelled());
}

TEST(Json, TypedFieldsNameTheProblem) {
    const Json doc = Json::parse(R"({"fps": "thirty", "m": [[1, 2], [3]], "n": [[1, null]]})");
    auto fps = requireNumber(doc, "fps", "a.json");
    ASSERT_FALSE(fps.ok());
    EXPECT_EQ(fps.error().message, "a.json: field 'fps': expected number, found string");
    size_t rows = 0;
    auto m = requireMatrix(doc, "m", 2, "a.json", &rows);
    ASSERT_FALSE(m.ok());
    EXPECT_EQ(m.error().code, ErrorCode::Shape);
    EXPECT_NE(m.error().message.find("row 1"), std::string::npos);
    auto n = requireMatrix(doc, "n", 2, "a.json", &rows);
    ASSERT_FALSE(n.ok());
    EXPECT_EQ(n.error().code, ErrorCode::Value);
    EXPECT_FALSE(requireField(doc, "missing", "a.json").ok());
    auto bad = parseJson("{\"a\": ", "b.json");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("b.json"), std::string::npos);
    // Found by the fuzzers (tests/fuzz/seeds/*/crash-number-overflow*): a number beyond a
    // double's range threw out_of_range through every JSON reader.
    auto overflow = parseJson("{\"fps\": 2e666}", "c.json");
    ASSERT_FALSE(overflow.ok());
    EXPECT_NE(overflow.error().message.find("c.json"), std::string::npos);
    // Lenient optional reads never throw on a wrong type.
    const Json odd = Json::parse(R"({"stage": 5, "step": "x", "loss": "y"})");
    EXPECT_EQ(stringOr(odd, "stage", "done"), "done");
    EXPECT_EQ(integerOr(odd, "step", 3), 3);
    EXPECT_EQ(numberOr(odd, "loss", 0.5), 0.5);
    EXPECT_EQ(stringOr(Json::array(), "stage", "done"), "done");
}

TEST(FileIo, AtomicWriteReplacesAndLeavesNoTemporaries) {
    const std::string dir = test::scratchDir("fileio");
    ASSERT_TRUE(writeFileAtomic(dir + "/f.txt", std::string("one")).ok());
    ASSERT_TRUE(writeFileAtomic(dir + "/f.txt", std::string("two")).ok());
    EXPECT_EQ(*readFileText(dir + "/f.txt"), "two");
    int files = 0;
    for (auto& e : std::filesystem::directory_iterator(dir))
        files += e.is_regular_file();
    EXPECT_EQ(files, 1);
    EXPECT_FALSE(writeFileAtomic(dir + "/no/such/dir/f.txt", std::string("x")).ok());
    // What a killed writer left is removed by the next write; a live writer's file is not.
    const std::string dead = dir + "/f.txt.tmp-999999999",
                      deadZip = dir + "/f.txt.tmp-999999998.Ab3x";
    const std::string live = dir + "/f.txt.tmp-" + std::to_string(::getppid());
    for (const std::string& f : {dead, deadZip, live})
        std::ofstream(f) << "partial";
    ASSERT_TRUE(writeFileAtomic(dir + "/f.txt", std::string("three")).ok());
    EXPECT_FALSE(std::filesystem::exists(dead));
    EXPECT_FALSE(std::filesystem::exists(deadZip));
    EXPECT_TRUE(std::filesystem::exists(live));
    std::filesystem::remove(live);
    EXPECT_FALSE(readFileBytes(dir).ok());
}

TEST(MemoryTuning, FreedLargeBlocksStayForReuse) {
#if defined(__SANITIZE_ADDRESS__)
    GTEST_SKIP() << "AddressSanitizer replaces malloc: there are no glibc tunables to test";
#endif
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    if (tunables && std::strstr(tunables, "glibc.malloc.")) {
        EXPECT_FALSE(ls::tuneAllocator());  // the user's tunables win
        GTEST_SKIP() << "GLIBC_TUNABLES sets malloc tunables";
    }
    ASSERT_TRUE(ls::tuneAllocator());
    EXPECT_TRUE(ls::tuneAllocator());  // idempotent
    // 8 MiB is above glibc's default mmap threshold (128 KiB, rising to at most 32 MiB): by
    // default it is mapped and unmapped again on free. Tuned, it comes from the heap and stays
    // there, free, for the next allocation.
    constexpr size_t kBlock = 8u << 20;
    void* block = std::malloc(kBlock);
    ASSERT_NE(block, nullptr);
    std::memset(block, 1, kBlock);
    std::free(block);
    EXPECT_GE(mallinfo2().fordblks, kBlock);
}
