#include "app/studio/projectfiles.h"

#include <algorithm>

#include <QFileDialog>
#include <QFileInfo>
#include <QMenu>
#include <QMessageBox>
#include <QSettings>

#include "app/studio/listenerview.h"
#include "app/studio/speakervideo.h"
#include "app/studio/studiodocument.h"
#include "app/studio/studiostatusbar.h"
#include "core/render/performancevideo.h"
#include "core/session/project.h"

namespace ls::studio {

ProjectFiles::ProjectFiles(StudioDocument* document, ListenerView* listener, SpeakerVideo* video,
                           StudioStatusBar* status, QWidget* window)
    : QObject(window),
      m_doc(document),
      m_listener(listener),
      m_video(video),
      m_status(status),
      m_window(window) {
    m_recentMenu = new QMenu(tr("Open &Recent"), window);
    rebuildRecentMenu();
}

QString ProjectFiles::suggestedName(const QString& suffix) const {
    return QString::fromStdString(m_doc->session()->clip().name()) + suffix;
}

bool ProjectFiles::confirmDiscard() {
    if (!m_doc->isModified())
        return true;
    const auto answer = QMessageBox::question(
        m_window, tr("Unsaved changes"),
        tr("The current performance has unsaved edits. Save them first?"),
        QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
    if (answer == QMessageBox::Cancel)
        return false;
    if (answer == QMessageBox::Save)
        return save(false);
    return true;
}

bool ProjectFiles::save(bool saveAs) {
    if (!m_doc->hasSession())
        return false;
    QString path = m_doc->projectPath();
    if (saveAs || path.isEmpty()) {
        const ClipSources& sources = m_doc->session()->clip().sources;
        const QString suggested =
            QFileInfo(QString::fromStdString(sources.audio.empty() ? sources.video : sources.audio))
                .absolutePath() +
            "/" + suggestedName(QLatin1String(kProjectExtension));
        path = QFileDialog::getSaveFileName(m_window, tr("Save project"), suggested,
                                            tr("Listener Studio project (*.lsproj)"));
        if (path.isEmpty())
            return false;
        if (!path.endsWith(QLatin1String(kProjectExtension)))
            path += QLatin1String(kProjectExtension);
    }
    const Status s = m_doc->save(path);
    if (!s.ok()) {
        m_status->reportProblem(tr("Cannot save"), QString::fromStdString(s.error().message));
        return false;
    }
    addRecent(path);
    Q_EMIT saved(path);
    m_status->showMessage(tr("Saved %1").arg(path), 5000);
    return true;
}

void ProjectFiles::addRecent(const QString& path) {
    QSettings settings;
    QStringList recent = settings.value(QStringLiteral("recentFiles")).toStringList();
    recent.removeAll(path);
    recent.prepend(QFileInfo(path).absoluteFilePath());
    while (recent.size() > 8)
        recent.removeLast();
    settings.setValue(QStringLiteral("recentFiles"), recent);
    rebuildRecentMenu();
}

void ProjectFiles::rebuildRecentMenu() {
    m_recentMenu->clear();
    const QStringList recent = QSettings().value(QStringLiteral("recentFiles")).toStringList();
    for (const QString& p : recent)
        m_recentMenu
            ->addAction(QFileInfo(p).fileName(), this, [this, p]() { Q_EMIT openRequested(p); })
            ->setToolTip(p);
    m_recentMenu->setEnabled(!recent.isEmpty());
}

void ProjectFiles::exportFile(const QString& title, const QString& suffix, const QString& filter,
                              const std::function<Status(const QString&)>& write) {
    if (!m_doc->hasSession())
        return;
    const QString path =
        QFileDialog::getSaveFileName(m_window, title, suggestedName(suffix), filter);
    if (path.isEmpty())
        return;
    const Status s = write(path);
    if (!s.ok())
        m_status->reportProblem(tr("Cannot export"), QString::fromStdString(s.error().message));
    else
        m_status->showMessage(tr("Exported %1").arg(path), 5000);
}

void ProjectFiles::exportFlame() {
    exportFile(tr("Export FLAME JSON"), QStringLiteral("_listener.json"),
               tr("FLAME sequence JSON (*.json)"),
               [this](const QString& path) { return m_doc->exportFlameJson(path); });
}

void ProjectFiles::exportNpy() {
    exportFile(tr("Export L2L npy"), QStringLiteral("_listener.npy"), tr("NumPy array (*.npy)"),
               [this](const QString& path) { return m_doc->exportNpy(path); });
}

void ProjectFiles::exportGltf() {
    exportFile(tr("Export glTF"), QStringLiteral("_listener.glb"),
               tr("Binary glTF (*.glb);;glTF JSON (*.gltf)"),
               [this](const QString& path) { return m_doc->exportGltf(path); });
}

void ProjectFiles::exportLiveLinkCsv() {
    exportFile(tr("Export ARKit / Live Link Face CSV"), QStringLiteral("_listener.csv"),
               tr("Live Link Face CSV (*.csv)"),
               [this](const QString& path) { return m_doc->exportLiveLinkCsv(path); });
}

void ProjectFiles::exportVideo() {
    if (!m_doc->hasSession())
        return;
    QString path = QFileDialog::getSaveFileName(
        m_window, tr("Export MP4 video"), suggestedName(QStringLiteral("_listener.mp4")),
        tr("MP4 video (*.mp4);;Matroska (*.mkv);;QuickTime (*.mov)"));
    if (path.isEmpty())
        return;
    if (QFileInfo(path).suffix().isEmpty())
        path += QStringLiteral(".mp4");
    exportVideoTo(path);
}

bool ProjectFiles::exportVideoTo(const QString& path, bool quiet) {
    if (!m_doc->hasSession() || m_doc->isBusy())
        return false;
    if (const Status whole = m_doc->checkWholeClip(); !whole.ok()) {
        if (!quiet)
            m_status->reportProblem(tr("Cannot export"),
                                    QString::fromStdString(whole.error().message));
        return false;
    }
    const Clip& clip = m_doc->session()->clip();
    PerformanceVideoSettings settings;
    settings.speakerVideo = clip.sources.video;
    settings.audioPath = clip.sources.audio.empty() ? clip.sources.video : clip.sources.audio;
    if (m_video->height() > 0)
        settings.height = settings.width = std::clamp(m_video->height(), 256, 1024);
    // The worker renders a snapshot: edits are refused while it runs, and the face is shared.
    auto motion = std::make_shared<const MotionSequence>(m_doc->session()->motion());
    std::shared_ptr<const FaceModel> face = m_listener->face();
    const std::string out = path.toStdString();
    auto summary = std::make_shared<PerformanceVideoSummary>();
    m_doc->runJob(
        tr("Rendering video"),
        [face, motion, settings, out, summary](Progress& progress) -> Status {
            LS_ASSIGN_OR_RETURN(*summary,
                                renderPerformanceVideo(*face, *motion, settings, out, progress));
            return {};
        },
        [this, path, summary, quiet](const Status& s) {
            if (s.ok())
                m_status->showMessage(
                    tr("Exported %1: %2 frames, %3x%4%5, %6 frames/s")
                        .arg(path)
                        .arg(summary->frames)
                        .arg(summary->width)
                        .arg(summary->height)
                        .arg(summary->hasAudio ? tr(", with audio") : QString())
                        .arg(summary->seconds > 0 ? summary->frames / summary->seconds : 0.0, 0,
                             'f', 1),
                    10000);
            else if (s.error().code == ErrorCode::Cancelled)
                m_status->showMessage(tr("Video export cancelled; %1 was not written").arg(path),
                                      8000);
            else
                m_status->reportProblem(tr("Cannot export video"),
                                        QString::fromStdString(s.error().message), quiet);
        });
    return true;
}

}  // namespace ls::studio
