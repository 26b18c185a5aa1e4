#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/base/result.h"

namespace ls {

// Reads a whole file; Io error naming the path when it cannot be opened or read.
Result<std::vector<uint8_t>> readFileBytes(const std::string& path);
Result<std::string> readFileText(const std::string& path);
// Writes to "<path>.tmp-<pid>", flushes it to disk and renames it over `path` (then flushes the
// folder), so a crash or a kill never leaves a half file: `path` is the old file or the new
// one. Temporary files that a killed writer left beside `path` are removed after a successful
// write (tests/session/tst_crashsafe kills writers to prove both).
Status writeFileAtomic(const std::string& path, const void* data, size_t size);
Status writeFileAtomic(const std::string& path, const std::string& text);
// The two ends of writeFileAtomic, for writers that produce the temporary file themselves
// (npz): the temporary name for `path` in this process, and the commit (flush, rename over
// `path`, flush the folder, remove what killed writers left); the temporary file is removed
// when the commit fails.
std::string atomicTempPath(const std::string& path);
Status commitAtomic(const std::string& tmp, const std::string& path);
// Creates the directory and its parents; Io error when that fails.
Status makeDirectories(const std::string& path);

}  // namespace ls
