#pragma once

#include <string>

namespace ls {

// What kind of expected failure happened. Callers branch on the code; people read the message.
enum class ErrorCode {
    Io,           // a file could not be opened, read or written
    Format,       // the bytes are not what the format says (bad magic, truncated, malformed)
    Shape,        // an array has the wrong rank or extent
    Value,        // a value is out of range or not finite (NaN, Inf)
    Unsupported,  // a valid but unsupported variant (dtype, version, codec)
    Mismatch,     // two inputs that must agree do not (lengths, configs, pairing hashes)
    NotFound,     // a required file, stream, field or key is missing
    InvalidArgument,
    Cancelled,  // the user cancelled a long operation
    Internal,
};

const char* errorCodeName(ErrorCode code);

// An expected failure. The message names the file, the field, what was expected and what was
// found, e.g. "data/x.npy: header: expected shape with 3 dims, found (12, 64)".
struct Error {
    ErrorCode code = ErrorCode::Internal;
    std::string message;

    // Returns a copy whose message is prefixed with "context: ".
    Error withContext(const std::string& context) const;
    // "format error: <message>"
    std::string describe() const;
};

Error makeError(ErrorCode code, std::string message);

}  // namespace ls
