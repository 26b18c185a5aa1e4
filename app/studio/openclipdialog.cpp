#include "app/studio/openclipdialog.h"

#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLineEdit>
#include <QPushButton>

#include "app/studio/clipsources.h"
#include "core/media/mediainfo.h"

namespace ls::studio {

OpenClipDialog::OpenClipDialog(QWidget* parent) : QDialog(parent) {
    setWindowTitle(tr("Open clip"));
    new QFormLayout(this);
    const QString media =
        tr("Media (*.mp4 *.mkv *.webm *.mov *.avi *.wav *.mp3 *.flac *.ogg);;All files (*)");
    const QString motion = tr("Motion (*.json *.npy);;All files (*)");
    m_media =
        addField(tr("Video or audio"), media, tr("The speaker clip: a video with sound or audio"));
    m_audio = addField(tr("Separate audio (optional)"), media,
                       tr("Audio for a video without a sound track"));
    m_speaker = addField(tr("Speaker motion (optional)"), motion,
                         tr("The speaker's FLAME motion (.json or .npy)"));
    m_truth = addField(tr("Ground-truth listener (optional)"), motion,
                       tr("A real listener track, shown as a ghost and in the plots"));
    connect(m_media, &QLineEdit::editingFinished, this, [this]() {
        if (!QFileInfo::exists(m_media->text()))
            return;
        const ClipSources s = siblingSources(m_media->text());
        if (m_speaker->text().isEmpty())
            m_speaker->setText(QString::fromStdString(s.speakerMotion));
        if (m_truth->text().isEmpty())
            m_truth->setText(QString::fromStdString(s.groundTruth));
    });
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Open | QDialogButtonBox::Cancel, this);
    static_cast<QFormLayout*>(layout())->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
}

QLineEdit* OpenClipDialog::addField(const QString& label, const QString& filter,
                                    const QString& tip) {
    auto* row = new QWidget(this);
    auto* h = new QHBoxLayout(row);
    h->setContentsMargins(0, 0, 0, 0);
    auto* edit = new QLineEdit(row);
    edit->setToolTip(tip);
    edit->setMinimumWidth(380);
    auto* browse = new QPushButton(tr("Browse..."), row);
    h->addWidget(edit);
    h->addWidget(browse);
    connect(browse, &QPushButton::clicked, this, [this, edit, filter, label]() {
        const QString p = QFileDialog::getOpenFileName(this, label, edit->text(), filter);
        if (!p.isEmpty())
            edit->setText(p);
    });
    static_cast<QFormLayout*>(layout())->addRow(label, row);
    return edit;
}

QString OpenClipDialog::mediaPath() const {
    return m_media->text();
}

Result<ClipSources> OpenClipDialog::sources() const {
    LS_ASSIGN_OR_RETURN(const MediaInfo info, probeMedia(m_media->text().toStdString()));
    ClipSources s;
    (info.hasVideo ? s.video : s.audio) = m_media->text().toStdString();
    if (!m_audio->text().isEmpty())
        s.audio = m_audio->text().toStdString();
    s.speakerMotion = m_speaker->text().toStdString();
    s.groundTruth = m_truth->text().toStdString();
    return s;
}

}  // namespace ls::studio
