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

// Lenient reads of optional members: the member `key` of `object` when `object` is an object
// holding `key` with a value of the fallback's type, else `fallback`. They never throw, whatever
// a (possibly hostile) file holds; nlohmann's value() throws on a wrong type.
std::string stringOr(const Json& object, const char* key, const std::string& fallback);
int64_t integerOr(const Json& object, const char* key, int64_t fallback);
double numberOr(const Json& object, const char* key, double fallback);

// "number", "string", "array", ...
std::string jsonTypeName(const Json& value);

}  // namespace ls
