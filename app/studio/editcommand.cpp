#include "app/studio/editcommand.h"

#include "app/studio/studiodocument.h"

namespace ls::studio {

namespace {

bool sameTrack(const TrackState& a, const TrackState& b) {
    if (a.tokens.size() != b.tokens.size() || a.sampling.size() != b.sampling.size())
        return false;
    for (size_t k = 0; k < a.tokens.size(); ++k) {
        const TokenEntry &x = a.tokens[k], &y = b.tokens[k];
        if (x.code != y.code || x.probability != y.probability || x.pinned != y.pinned ||
            x.seed != y.seed || x.origin != y.origin)
            return false;
        if (!(a.sampling[k] == b.sampling[k]))
            return false;
    }
    return true;
}

}  // namespace

EditCommand::EditCommand(StudioDocument& document, const QString& text, Operation operation)
    : m_document(document), m_operation(std::move(operation)) {
    setText(text);
}

void EditCommand::redo() {
    Session* session = m_document.session();
    if (!session)
        return;
    std::vector<int> changed;
    if (!m_done) {
        m_before = session->state();
        changed = m_operation(*session);
        m_after = session->state();
        m_done = true;
        if (sameTrack(m_before, m_after))
            setObsolete(true);
    } else {
        auto restored = session->restore(m_after);
        if (restored.ok())
            changed = *restored;
    }
    m_document.notifyTokensChanged(changed);
}

void EditCommand::undo() {
    Session* session = m_document.session();
    if (!session)
        return;
    auto restored = session->restore(m_before);
    m_document.notifyTokensChanged(restored.ok() ? *restored : std::vector<int>{});
}

}  // namespace ls::studio
