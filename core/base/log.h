#pragma once

#include <string>

namespace ls {

enum class LogLevel { Debug = 0, Info = 1, Warning = 2, Error = 3 };

// Minimal stderr logging for the CLI and diagnostics. Thread-safe.
void setLogLevel(LogLevel level);
LogLevel logLevel();
void logMessage(LogLevel level, const std::string& message);
inline void logInfo(const std::string& m) {
    logMessage(LogLevel::Info, m);
}
inline void logWarning(const std::string& m) {
    logMessage(LogLevel::Warning, m);
}
inline void logDebug(const std::string& m) {
    logMessage(LogLevel::Debug, m);
}

}  // namespace ls
