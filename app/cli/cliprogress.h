#pragma once

#include <chrono>
#include <string>

#include "core/base/progress.h"

namespace ls::cli {

// Prints "<stage> <done>/<total> (<pct>%) eta <s>" lines to stderr, at most a few per second,
// and turns Ctrl-C (SIGINT) into cancellation.
class CliProgress final : public Progress {
public:
    CliProgress();
    ~CliProgress() override;
    void update(int64_t done, int64_t total, std::string_view stage) override;
    bool isCancelled() const override;

private:
    std::chrono::steady_clock::time_point m_start;
    std::chrono::steady_clock::time_point m_lastPrint;
    std::string m_lastStage;
};

}  // namespace ls::cli
