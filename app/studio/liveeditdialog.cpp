#include "app/studio/liveeditdialog.h"

#include <QUndoStack>

#include "app/studio/studiodocument.h"

namespace ls::studio {

namespace {

// Each dialog's edits merge with each other and with no one else's.
int nextMergeKey() {
    static int key = 1000;
    return ++key;
}

}  // namespace

LiveEditDialog::LiveEditDialog(StudioDocument* document, QWidget* parent)
    : QDialog(parent),
      m_doc(document),
      m_mergeKey(nextMergeKey()),
      m_indexAtOpen(document->undoStack()->index()) {}

void LiveEditDialog::reject() {
    QUndoStack* undo = m_doc->undoStack();
    if (undo->index() == m_indexAtOpen + 1 && undo->command(m_indexAtOpen) &&
        undo->command(m_indexAtOpen)->id() == m_mergeKey)
        undo->undo();
    QDialog::reject();
}

}  // namespace ls::studio
