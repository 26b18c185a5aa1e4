#pragma once

#include <functional>
#include <vector>

#include <QUndoCommand>

#include "core/session/session.h"

namespace ls::studio {

class StudioDocument;

// One user edit of the token track. The first redo() runs the edit on the Session and keeps
// exact before/after snapshots; undo() and later redo()s restore them, so undo/redo never
// depend on re-deriving anything and are bit-exact. An edit that changes nothing marks itself
// obsolete, so QUndoStack drops it.
class EditCommand final : public QUndoCommand {
public:
    using Operation = std::function<std::vector<int>(Session&)>;
    // `mergeKey` >= 0: a later edit with the same key merges into this one (one undo step for a
    // dialog's live changes).
    EditCommand(StudioDocument& document, const QString& text, Operation operation,
                int mergeKey = -1);

    void redo() override;
    void undo() override;
    int id() const override { return m_mergeKey; }
    bool mergeWith(const QUndoCommand* other) override;

private:
    StudioDocument& m_document;
    Operation m_operation;
    TrackState m_before, m_after;
    bool m_done = false;
    int m_mergeKey = -1;
};

}  // namespace ls::studio
