#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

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

}  // namespace ls::test
