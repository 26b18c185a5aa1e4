#include "core/base/progress.h"

namespace ls {

namespace {
class NullProgress final : public Progress {
public:
    void update(int64_t, int64_t, std::string_view) override {}
};
}  // namespace

Progress& nullProgress() {
    static NullProgress instance;
    return instance;
}

void CallbackProgress::update(int64_t done, int64_t total, std::string_view stage) {
    if (m_callback)
        m_callback(done, total, stage);
}

void SubProgress::update(int64_t done, int64_t total, std::string_view stage) {
    const int64_t mapped = total > 0 ? m_offset + (m_span * done) / total : m_offset;
    m_parent.update(mapped, m_parentTotal, stage);
}

}  // namespace ls
