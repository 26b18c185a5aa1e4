#pragma once

#include <map>
#include <string>

#include "core/base/npyarray.h"

namespace ls {

using NpzArchive = std::map<std::string, NpyArray>;

// Reads every member of a .npz (zip of .npy files, stored or deflated). Member names lose
// their ".npy" suffix. Errors name the archive and the member.
Result<NpzArchive> readNpz(const std::string& path, const NpyLimits& limits = {});
// Same, from bytes in memory (used by the fuzzer and by bundles).
Result<NpzArchive> parseNpz(const uint8_t* data, size_t size, const std::string& name,
                            const NpyLimits& limits = {});
// Writes a deflate-compressed .npz atomically.
Status writeNpz(const std::string& path, const NpzArchive& arrays);

}  // namespace ls
