#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace ls {

// The progress + cancellation interface every long operation takes. Operations call update()
// as they go and poll isCancelled() between units of work; when cancelled they stop, clean up
// and return ErrorCode::Cancelled. Implementations must be callable from a worker thread.
class Progress {
public:
    virtual ~Progress() = default;
    // `done` of `total` units (total <= 0: unknown), with a short human-readable stage name.
    virtual void update(int64_t done, int64_t total, std::string_view stage) = 0;
    virtual bool isCancelled() const { return false; }
};

// Ignores updates and is never cancelled.
Progress& nullProgress();

// Forwards updates to a callback; cancel() may be called from any thread.
class CallbackProgress final : public Progress {
public:
    using Callback = std::function<void(int64_t done, int64_t total, std::string_view stage)>;
    explicit CallbackProgress(Callback callback) : m_callback(std::move(callback)) {}
    void update(int64_t done, int64_t total, std::string_view stage) override;
    bool isCancelled() const override { return m_cancelled.load(); }
    void cancel() { m_cancelled.store(true); }

private:
    Callback m_callback;
    std::atomic<bool> m_cancelled{false};
};

// Maps a sub-range of work onto a parent: units [0, total) of this step become
// [offset, offset + span) of the parent's `parentTotal`.
class SubProgress final : public Progress {
public:
    SubProgress(Progress& parent, int64_t offset, int64_t span, int64_t parentTotal)
        : m_parent(parent), m_offset(offset), m_span(span), m_parentTotal(parentTotal) {}
    void update(int64_t done, int64_t total, std::string_view stage) override;
    bool isCancelled() const override { return m_parent.isCancelled(); }

private:
    Progress& m_parent;
    int64_t m_offset, m_span, m_parentTotal;
};

}  // namespace ls
