#include "core/base/json.h"

#include <cmath>

#include "core/base/fileio.h"

namespace ls {

std::string jsonTypeName(const Json& value) {
    if (value.is_number())
        return "number";
    return value.type_name();
}

Result<Json> parseJson(const std::string& text, const std::string& name) {
    try {
        return Json::parse(text);
    } catch (const Json::parse_error& e) {
        return makeError(ErrorCode::Format,
                         name + ": not valid JSON (byte " + std::to_string(e.byte) + ")");
    } catch (const Json::out_of_range&) {
        // A number literal beyond the range of a double (1e999).
        return makeError(ErrorCode::Format, name + ": not valid JSON (a number out of range)");
    }
}

std::string stringOr(const Json& object, const char* key, const std::string& fallback) {
    if (!object.is_object())
        return fallback;
    auto it = object.find(key);
    return it != object.end() && it->is_string() ? it->get<std::string>() : fallback;
}

int64_t integerOr(const Json& object, const char* key, int64_t fallback) {
    if (!object.is_object())
        return fallback;
    auto it = object.find(key);
    return it != object.end() && it->is_number_integer() ? it->get<int64_t>() : fallback;
}

double numberOr(const Json& object, const char* key, double fallback) {
    if (!object.is_object())
        return fallback;
    auto it = object.find(key);
    return it != object.end() && it->is_number() ? it->get<double>() : fallback;
}

Result<Json> readJsonFile(const std::string& path) {
    LS_ASSIGN_OR_RETURN(std::string text, readFileText(path));
    return parseJson(text, path);
}

Status writeJsonFile(const std::string& path, const Json& value) {
    std::string text = value.dump(2);
    text.push_back('\n');
    return writeFileAtomic(path, text);
}

Result<const Json*> requireField(const Json& object, const std::string& key,
                                 const std::string& where) {
    if (!object.is_object())
        return makeError(ErrorCode::Format,
                         where + ": expected an object, found " + jsonTypeName(object));
    auto it = object.find(key);
    if (it == object.end())
        return makeError(ErrorCode::NotFound, where + ": missing field '" + key + "'");
    return &*it;
}

Result<double> requireNumber(const Json& object, const std::string& key, const std::string& where) {
    LS_ASSIGN_OR_RETURN(const Json* field, requireField(object, key, where));
    if (!field->is_number())
        return makeError(
            ErrorCode::Format,
            where + ": field '" + key + "': expected number, found " + jsonTypeName(*field));
    const double v = field->get<double>();
    if (!std::isfinite(v))
        return makeError(ErrorCode::Value,
                         where + ": field '" + key + "': expected a finite number");
    return v;
}

Result<std::string> requireString(const Json& object, const std::string& key,
                                  const std::string& where) {
    LS_ASSIGN_OR_RETURN(const Json* field, requireField(object, key, where));
    if (!field->is_string())
        return makeError(
            ErrorCode::Format,
            where + ": field '" + key + "': expected string, found " + jsonTypeName(*field));
    return field->get<std::string>();
}

Result<std::vector<float>> requireMatrix(const Json& object, const std::string& key, size_t cols,
                                         const std::string& where, size_t* rows) {
    LS_ASSIGN_OR_RETURN(const Json* field, requireField(object, key, where));
    const std::string at = where + ": field '" + key + "'";
    if (!field->is_array())
        return makeError(ErrorCode::Format,
                         at + ": expected array of rows, found " + jsonTypeName(*field));
    std::vector<float> values;
    values.reserve(field->size() * cols);
    size_t r = 0;
    for (const Json& row : *field) {
        if (!row.is_array())
            return makeError(ErrorCode::Format, at + ": row " + std::to_string(r) +
                                                    ": expected array, found " + jsonTypeName(row));
        if (row.size() != cols)
            return makeError(ErrorCode::Shape, at + ": row " + std::to_string(r) + ": expected " +
                                                   std::to_string(cols) + " values, found " +
                                                   std::to_string(row.size()));
        size_t c = 0;
        for (const Json& v : row) {
            // JSON has no NaN; nlohmann writes non-finite floats as null, so null means NaN here.
            if (!v.is_number())
                return makeError(
                    v.is_null() ? ErrorCode::Value : ErrorCode::Format,
                    at + ": row " + std::to_string(r) + ", column " + std::to_string(c) +
                        ": expected a finite number, found " +
                        (v.is_null() ? std::string("null (NaN or Inf)") : jsonTypeName(v)));
            const double d = v.get<double>();
            if (!std::isfinite(d) || std::fabs(d) > 3.4e38)
                return makeError(ErrorCode::Value, at + ": row " + std::to_string(r) + ", column " +
                                                       std::to_string(c) +
                                                       ": value out of float range");
            values.push_back(static_cast<float>(d));
            ++c;
        }
        ++r;
    }
    if (rows)
        *rows = r;
    return values;
}

}  // namespace ls
