#include "app/studio/liveeditdialog.h"

#include "app/studio/studiodocument.h"

namespace ls::studio {

LiveEditDialog::LiveEditDialog(StudioDocument* document, QWidget* parent)
    : QDialog(parent), m_doc(document), m_open(document->beginLiveEdit()) {}

LiveEditDialog::~LiveEditDialog() {
    if (m_open)
        m_doc->cancelLiveEdit();
}

void LiveEditDialog::accept() {
    if (m_open)
        m_doc->commitLiveEdit(editText());
    m_open = false;
    QDialog::accept();
}

void LiveEditDialog::reject() {
    if (m_open)
        m_doc->cancelLiveEdit();
    m_open = false;
    QDialog::reject();
}

}  // namespace ls::studio
