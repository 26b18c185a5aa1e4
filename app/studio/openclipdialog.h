#pragma once

#include <QDialog>

#include "core/base/result.h"
#include "core/session/clip.h"

class QLineEdit;

namespace ls::studio {

// File > Open Clip: the speaker's video or audio, and optionally a separate audio file, the
// speaker's motion and a ground-truth listener. Choosing the media fills in the motion files
// found beside it (siblingSources) where those fields are empty.
class OpenClipDialog final : public QDialog {
    Q_OBJECT
public:
    explicit OpenClipDialog(QWidget* parent);

    QString mediaPath() const;
    // The sources as entered; an error naming the media file when it cannot be read.
    Result<ClipSources> sources() const;

private:
    QLineEdit* addField(const QString& label, const QString& filter, const QString& tip);

    QLineEdit* m_media = nullptr;
    QLineEdit* m_audio = nullptr;
    QLineEdit* m_speaker = nullptr;
    QLineEdit* m_truth = nullptr;
};

}  // namespace ls::studio
