#include "core/base/log.h"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace ls {

namespace {
std::atomic<int> g_level{static_cast<int>(LogLevel::Info)};
std::mutex g_mutex;
}  // namespace

void setLogLevel(LogLevel level) {
    g_level.store(static_cast<int>(level));
}
LogLevel logLevel() {
    return static_cast<LogLevel>(g_level.load());
}

void logMessage(LogLevel level, const std::string& message) {
    if (static_cast<int>(level) < g_level.load())
        return;
    static const char* const kPrefix[] = {"debug: ", "", "warning: ", "error: "};
    std::lock_guard<std::mutex> lock(g_mutex);
    std::fprintf(stderr, "%s%s\n", kPrefix[static_cast<int>(level)], message.c_str());
}

}  // namespace ls
