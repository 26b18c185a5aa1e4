#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/base/result.h"

namespace ls {

// Reads a whole file; Io error naming the path when it cannot be opened or read.
Result<std::vector<uint8_t>> readFileBytes(const std::string& path);
Result<std::string> readFileText(const std::string& path);
// Writes to "<path>.tmp-<pid>" and renames over `path`, so a crash never leaves a half file.
Status writeFileAtomic(const std::string& path, const void* data, size_t size);
Status writeFileAtomic(const std::string& path, const std::string& text);
// Creates the directory and its parents; Io error when that fails.
Status makeDirectories(const std::string& path);

}  // namespace ls
