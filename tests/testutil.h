#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <unistd.h>

#include "core/base/progress.h"

namespace ls::test {

// A fresh scratch directory for one test: $LS_TEST_TMP/<name> (or the system temp dir).
inline std::string scratchDir(const std::string& name) {
    const char* root = std::getenv("LS_TEST_TMP");
    std::filesystem::path dir =
        std::filesystem::path(root ? root : std::filesystem::temp_directory_path().string()) / name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir.string();
}

// The process scratch directories made so far. A gtest process whose tests all passed removes
// them as it ends (tests/scratchcleanup.cpp): one folder per ctest case would otherwise pile up
// gigabytes over a run. A failing process keeps its folders to look at.
inline std::vector<std::string>& processScratchDirs() {
    static std::vector<std::string> dirs;
    return dirs;
}

// A scratch directory private to this test process: ctest runs the cases of one gtest binary
// as parallel processes, so a fixture shared by a process's cases must not share a folder with
// another process.
inline std::string processScratchDir(const std::string& name) {
    std::string dir = scratchDir(name + "-" + std::to_string(::getpid()));
    processScratchDirs().push_back(dir);
    return dir;
}

// Progress that asks to cancel once `n` units are reported done (Ctrl-C in the middle of work).
class CancelAfter final : public Progress {
public:
    explicit CancelAfter(int64_t n) : m_n(n) {}
    void update(int64_t done, int64_t, std::string_view) override { m_done = done; }
    bool isCancelled() const override { return m_done >= m_n; }

private:
    int64_t m_n, m_done = 0;
};

}  // namespace ls::test
