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
    EditCommand(StudioDocument& document, const QString& text, Operation operation);
    // An edit already made on the session (a dialog's live changes): from `before` to `after`,
    // the session's state now; the first redo() changes nothing.
    EditCommand(StudioDocument& document, const QString& text, TrackState before, TrackState after);

    void redo() override;
    void undo() override;

private:
    StudioDocument& m_document;
    Operation m_operation;
    TrackState m_before, m_after;
    bool m_done = false;
    bool m_skipRedo = false;
};

}  // namespace ls::studio
