// Crash-safe saves, proven by killing the writer: a child process saves a project, a FLAME
// JSON export or a model bundle over and over and is killed with SIGKILL at random moments;
// the file must then be one of the two complete versions, and the next save must succeed and
// leave no temporary file behind.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/base/fileio.h"
#include "tests/testutil.h"

extern char** environ;

namespace ls {
namespace {

namespace fs = std::filesystem;

struct Child {
    pid_t pid = -1;
    int out = -1;  // its stdout
};

Child spawnWriter(const std::string& kind, const std::string& path, const std::string& mode) {
    int pipeFds[2];
    EXPECT_EQ(::pipe2(pipeFds, O_CLOEXEC), 0);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, pipeFds[1], STDOUT_FILENO);
    const std::string exe = LS_CRASHSAVE_CHILD;
    std::vector<char*> argv = {const_cast<char*>(exe.c_str()), const_cast<char*>(kind.c_str()),
                               const_cast<char*>(path.c_str()), const_cast<char*>(mode.c_str()),
                               nullptr};
    Child c;
    EXPECT_EQ(posix_spawn(&c.pid, exe.c_str(), &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
    ::close(pipeFds[1]);
    c.out = pipeFds[0];
    return c;
}

int waitFor(Child& c) {
    int status = 0;
    ::waitpid(c.pid, &status, 0);
    if (c.out >= 0)
        ::close(c.out);
    return status;
}

// Runs the writer once, to completion.
void writeOnce(const std::string& kind, const std::string& path, int version) {
    Child c = spawnWriter(kind, path, std::to_string(version));
    const int status = waitFor(c);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << kind << " version " << version;
}

std::vector<uint8_t> bytesOf(const std::string& path) {
    auto bytes = readFileBytes(path);
    return bytes.ok() ? *bytes : std::vector<uint8_t>{};
}

std::vector<std::string> tempsBeside(const std::string& path) {
    std::vector<std::string> temps;
    const std::string prefix = fs::path(path).filename().string() + ".tmp-";
    for (const auto& entry : fs::directory_iterator(fs::path(path).parent_path()))
        if (entry.path().filename().string().rfind(prefix, 0) == 0)
            temps.push_back(entry.path().filename().string());
    return temps;
}

void killDuringSaves(const std::string& kind, const std::string& file, int kills) {
    const std::string dir = test::scratchDir("crashsafe_" + kind);
    const std::string target = dir + "/" + file;
    writeOnce(kind, dir + "/v0", 0);
    writeOnce(kind, dir + "/v1", 1);
    const std::vector<uint8_t> v0 = bytesOf(dir + "/v0"), v1 = bytesOf(dir + "/v1");
    ASSERT_FALSE(v0.empty());
    ASSERT_NE(v0, v1);
    fs::copy_file(dir + "/v0", target);

    std::mt19937 rng(1234);
    int midWrite = 0, asOld = 0, asNew = 0;
    // At least `kills` kills, and more (up to 200) until three have landed inside a save.
    int k = 0;
    for (; k < kills || (midWrite < 3 && k < 200); ++k) {
        Child c = spawnWriter(kind, target, "forever");
        // "ready <microseconds one save took>": kill within three saves' time.
        std::string line;
        char ch = 0;
        while (::read(c.out, &ch, 1) == 1 && ch != '\n')
            line += ch;
        ASSERT_EQ(line.rfind("ready ", 0), 0u) << "the writer did not start: " << line;
        const long saveUs = std::max(1L, std::atol(line.c_str() + 6));
        std::uniform_int_distribution<long> delayUs(0, 3 * saveUs);
        std::this_thread::sleep_for(std::chrono::microseconds(delayUs(rng)));
        ::kill(c.pid, SIGKILL);
        const int status = waitFor(c);
        ASSERT_TRUE(WIFSIGNALED(status))
            << "the writer stopped by itself (status " << status << ")";
        const std::vector<uint8_t> now = bytesOf(target);
        ASSERT_TRUE(now == v0 || now == v1)
            << kind << ": after kill " << k << " the file is neither version (" << now.size()
            << " bytes; versions are " << v0.size() << " and " << v1.size() << ")";
        (now == v0 ? asOld : asNew) += 1;
        for (const std::string& t : tempsBeside(target))
            if (t.find(".tmp-" + std::to_string(c.pid)) != std::string::npos) {
                ++midWrite;  // this writer was killed inside a save
                break;
            }
    }
    std::printf("%s: %d kills, %d mid-write (a temporary file left), file old %d / new %d\n",
                kind.c_str(), k, midWrite, asOld, asNew);
    // Random moments over many writes: some kills must have landed inside a write.
    EXPECT_GT(midWrite, 0);
    // The next save completes and removes what the killed writers left.
    writeOnce(kind, target, 1);
    EXPECT_EQ(bytesOf(target), v1);
    EXPECT_TRUE(tempsBeside(target).empty()) << tempsBeside(target).front();
}

TEST(CrashSafe, AKilledProjectSaveLeavesTheOldOrTheNewProject) {
    killDuringSaves("project", "take.lsproj", 15);
}

TEST(CrashSafe, AKilledFlameJsonExportLeavesTheOldOrTheNewFile) {
    killDuringSaves("flame-json", "take.json", 15);
}

TEST(CrashSafe, AKilledBundleWriteLeavesTheOldOrTheNewModel) {
    killDuringSaves("bundle", "model.lsm", 10);
}

}  // namespace
}  // namespace ls
