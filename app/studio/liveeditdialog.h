#pragma once

#include <QDialog>

namespace ls::studio {

class StudioDocument;

// A dialog whose every change applies to the session at once (StudioDocument::liveEdit), so
// the views follow it; OK makes all of them one undo step (editText() names it), Cancel
// restores the session exactly as it was when the dialog opened.
class LiveEditDialog : public QDialog {
    Q_OBJECT
public:
    LiveEditDialog(StudioDocument* document, QWidget* parent);
    ~LiveEditDialog() override;
    void accept() override;
    void reject() override;

protected:
    StudioDocument* document() const { return m_doc; }
    // The undo step's name.
    virtual QString editText() const = 0;

private:
    StudioDocument* m_doc;
    bool m_open = false;
};

}  // namespace ls::studio
