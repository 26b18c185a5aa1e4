#include "app/studio/editcommand.h"

#include "app/studio/studiodocument.h"

namespace ls::studio {

namespace {

bool sameTrack(const TrackState& a, const TrackState& b) {
    return a.tokens == b.tokens && a.sampling == b.sampling && a.adjustments == b.adjustments;
}

}  // namespace

EditCommand::EditCommand(StudioDocument& document, const QString& text, Operation operation)
    : m_document(document), m_operation(std::move(operation)) {
    setText(text);
}

EditCommand::EditCommand(StudioDocument& document, const QString& text, TrackState before,
                         TrackState after)
    : m_document(document), m_before(std::move(before)), m_after(std::move(after)), m_done(true) {
    setText(text);
    m_skipRedo = true;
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
    } else if (m_skipRedo) {
        m_skipRedo = false;  // the session is at m_after already
        return;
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
