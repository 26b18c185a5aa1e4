#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/base/result.h"

namespace ls {

using Json = nlohmann::json;

// Parses a JSON file; errors name the file and, for syntax errors, the byte offset.
Result<Json> readJsonFile(const std::string& path);
Result<Json> parseJson(const std::string& text, const std::string& name);
// Pretty-printed (indent 2) with a trailing newline, written atomically.
Status writeJsonFile(const std::string& path, const Json& value);

// Typed field access with errors of the form "<where>: field 'fps': expected number, found string".
// `where` is the file name plus a JSON path, e.g. "take.json: provenance".
Result<const Json*> requireField(const Json& object, const std::string& key,
                                 const std::string& where);
Result<double> requireNumber(const Json& object, const std::string& key, const std::string& where);
Result<std::string> requireString(const Json& object, const std::string& key,
                                  const std::string& where);
// A rows x cols matrix given as an array of equal-length arrays of finite numbers, row-major.
Result<std::vector<float>> requireMatrix(const Json& object, const std::string& key, size_t cols,
                                         const std::string& where, size_t* rows);

// "number", "string", "array", ...
std::string jsonTypeName(const Json& value);

}  // namespace ls
