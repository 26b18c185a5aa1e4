#include "app/studio/editcommand.h"

#include "app/studio/studiodocument.h"

namespace ls::studio {

namespace {

bool sameTrack(const TrackState& a, const TrackState& b) {
    return a.tokens == b.tokens && a.sampling == b.sampling && a.adjustments == b.adjustments;
}

}  // namespace

EditCommand::EditCommand(StudioDocument& document, const QString& text, Operation operation,
                         int mergeKey)
    : m_document(document), m_operation(std::move(operation)), m_mergeKey(mergeKey) {
    setText(text);
}

bool EditCommand::mergeWith(const QUndoCommand* other) {
    const auto* next = dynamic_cast<const EditCommand*>(other);
    if (!next || m_mergeKey < 0 || next->m_mergeKey != m_mergeKey)
        return false;
    // This command now goes from its own before to the other's after.
    m_after = next->m_after;
    m_operation = next->m_operation;
    setText(next->text());
    setObsolete(sameTrack(m_before, m_after));
    return true;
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
