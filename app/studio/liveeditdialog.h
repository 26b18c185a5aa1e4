#pragma once

#include <QDialog>

namespace ls::studio {

class StudioDocument;

// A dialog whose every change is an edit applied at once (so the views follow it), all of them
// merged into one undo step by mergeKey(); Cancel (reject) takes that step back.
class LiveEditDialog : public QDialog {
    Q_OBJECT
public:
    LiveEditDialog(StudioDocument* document, QWidget* parent);
    void reject() override;

protected:
    // The key this dialog's edits carry (EditCommand merges them).
    int mergeKey() const { return m_mergeKey; }
    StudioDocument* document() const { return m_doc; }

private:
    StudioDocument* m_doc;
    int m_mergeKey;
    int m_indexAtOpen;
};

}  // namespace ls::studio
