#include "app/cli/cliprogress.h"

#include <atomic>
#include <csignal>
#include <cstdio>

namespace ls::cli {

namespace {
std::atomic<bool> g_interrupted{false};
void onSigint(int) {
    g_interrupted.store(true);
}
}  // namespace

CliProgress::CliProgress() : m_start(std::chrono::steady_clock::now()), m_lastPrint(m_start) {
    std::signal(SIGINT, onSigint);
}

CliProgress::~CliProgress() {
    std::signal(SIGINT, SIG_DFL);
}

void CliProgress::update(int64_t done, int64_t total, std::string_view stage) {
    const auto now = std::chrono::steady_clock::now();
    const bool finished = total > 0 && done >= total;
    const bool newStage = stage != m_lastStage;
    if (!finished && !newStage && now - m_lastPrint < std::chrono::milliseconds(250))
        return;
    m_lastPrint = now;
    m_lastStage = std::string(stage);
    const double elapsed = std::chrono::duration<double>(now - m_start).count();
    if (total > 0) {
        const double fraction = double(done) / double(total);
        const double eta = fraction > 0 ? elapsed * (1 - fraction) / fraction : 0.0;
        std::fprintf(stderr, "%.*s %lld/%lld (%3.0f%%) elapsed %.1fs eta %.1fs\n",
                     int(stage.size()), stage.data(), (long long)done, (long long)total,
                     100 * fraction, elapsed, eta);
    } else {
        std::fprintf(stderr, "%.*s %lld elapsed %.1fs\n", int(stage.size()), stage.data(),
                     (long long)done, elapsed);
    }
}

bool CliProgress::isCancelled() const {
    return g_interrupted.load();
}

}  // namespace ls::cli
