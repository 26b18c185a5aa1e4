#include "core/base/error.h"

namespace ls {

const char* errorCodeName(ErrorCode code) {
    switch (code) {
        case ErrorCode::Io:
            return "i/o error";
        case ErrorCode::Format:
            return "format error";
        case ErrorCode::Shape:
            return "shape error";
        case ErrorCode::Value:
            return "value error";
        case ErrorCode::Unsupported:
            return "unsupported";
        case ErrorCode::Mismatch:
            return "mismatch";
        case ErrorCode::NotFound:
            return "not found";
        case ErrorCode::InvalidArgument:
            return "invalid argument";
        case ErrorCode::Cancelled:
            return "cancelled";
        case ErrorCode::Internal:
            return "internal error";
    }
    return "error";
}

Error Error::withContext(const std::string& context) const {
    return Error{code, context + ": " + message};
}

std::string Error::describe() const {
    return std::string(errorCodeName(code)) + ": " + message;
}

Error makeError(ErrorCode code, std::string message) {
    return Error{code, std::move(message)};
}

}  // namespace ls
