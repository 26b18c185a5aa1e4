#include "app/studio/clipopener.h"

#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>

#include "app/studio/clipsources.h"
#include "app/studio/listenerview.h"
#include "app/studio/openclipdialog.h"
#include "app/studio/projectfiles.h"
#include "app/studio/studiodocument.h"
#include "app/studio/studiostatusbar.h"
#include "core/model/modelbundle.h"
#include "core/session/modelchoice.h"
#include "core/session/project.h"

namespace ls::studio {

ClipOpener::ClipOpener(StudioDocument* document, ProjectFiles* files, ListenerView* listener,
                       StudioStatusBar* status, QWidget* window)
    : QObject(window),
      m_doc(document),
      m_files(files),
      m_listener(listener),
      m_status(status),
      m_window(window) {
    const QString dir = modelsDirectory();
    m_audioModelPath = dir + "/studio-audio.lsm";
    setModelPath(dir + "/studio.lsm");
}

void ClipOpener::setModelPath(const QString& path) {
    m_modelPath = path;
    m_status->setModel(path);
}

bool ClipOpener::openClip(const QString& path, bool quiet) {
    if (path.endsWith(QLatin1String(kProjectExtension))) {
        if (!m_files->confirmDiscard())
            return false;
        m_doc->openProject(path, [this, path, quiet](const Status& s) {
            if (!s.ok()) {
                m_status->reportProblem(tr("Cannot open project"),
                                        QString::fromStdString(s.error().message), quiet);
            } else {
                m_files->addRecent(path);
                m_listener->reportFaceProblem(quiet);
            }
        });
        return true;
    }
    auto sources = sourcesForMedia(path);
    if (!sources.ok()) {
        m_status->reportProblem(tr("Cannot open clip"),
                                QString::fromStdString(sources.error().message), quiet);
        return false;
    }
    const bool ok = openSources(*sources, quiet);
    if (ok)
        m_files->addRecent(path);
    return ok;
}

bool ClipOpener::openSources(const ClipSources& sources, bool quiet) {
    if (m_doc->isBusy()) {
        m_status->reportProblem(
            tr("Cannot open clip"),
            tr("The studio is still busy (%1); wait for it or press Cancel, then open the "
               "clip again.")
                .arg(m_status->currentMessage()),
            quiet);
        return false;
    }
    if (!m_files->confirmDiscard())
        return false;
    if (sources.speakerMotion.empty() && !sources.video.empty()) {
        const QString cached = trackCachePath(QString::fromStdString(sources.video));
        if (QFileInfo::exists(cached)) {
            ClipSources withTrack = sources;
            withTrack.speakerMotion = cached.toStdString();
            return openWithModel(withTrack, quiet, tr("speaker motion tracked earlier (cached)"));
        }
        trackThenOpen(sources, quiet);
        return true;
    }
    return openWithModel(sources, quiet);
}

void ClipOpener::trackThenOpen(const ClipSources& sources, bool quiet) {
    const std::string video = sources.video;
    const QString out = trackCachePath(QString::fromStdString(video));
    QDir().mkpath(QFileInfo(out).absolutePath());
    std::shared_ptr<const FaceModel> face = m_listener->face();
    auto summary = std::make_shared<QString>();
    m_doc->runJob(
        tr("Tracking the speaker's face"),
        [video, out, face, summary](Progress& progress) -> Status {
            LS_ASSIGN_OR_RETURN(*summary, trackSpeakerToFile(*face, video, out, progress));
            return {};
        },
        [this, sources, out, summary, quiet](const Status& s) {
            ClipSources next = sources;
            QString note;
            if (s.ok()) {
                next.speakerMotion = out.toStdString();
                note = *summary;
            } else if (s.error().code == ErrorCode::Cancelled) {
                m_status->showMessage(tr("Tracking cancelled; the clip was not opened"), 8000);
                return;
            } else {
                note = tr("no speaker motion (%1)").arg(QString::fromStdString(s.error().message));
            }
            openWithModel(next, quiet, note);
        });
}

bool ClipOpener::openWithModel(const ClipSources& sources, bool quiet, const QString& note) {
    auto choice = chooseModelForClip(!sources.speakerMotion.empty(), m_modelPath.toStdString(),
                                     m_audioModelPath.toStdString());
    if (!choice.ok()) {
        m_status->reportProblem(tr("Cannot open clip"),
                                QString::fromStdString(choice.error().message), quiet);
        return false;
    }
    const QString model = QString::fromStdString(choice->path);
    if (choice->fellBack)
        m_openNote = tr("No speaker motion track%1: using the audio-only model %2")
                         .arg(note.isEmpty() ? QString() : " (" + note + ")")
                         .arg(QFileInfo(model).fileName());
    if (m_openNote.isEmpty() && !note.isEmpty())
        m_openNote = note;
    m_doc->open(sources, model, 7, [this, quiet, model](const Status& s) {
        const QString openNote = std::exchange(m_openNote, QString());
        if (!s.ok()) {
            m_status->reportProblem(tr("Cannot open clip"),
                                    QString::fromStdString(s.error().message), quiet);
            return;
        }
        m_status->setModel(model);
        if (!openNote.isEmpty())
            m_status->showMessage(tr("Opened %1 \u00b7 %2").arg(m_doc->clipDescription(), openNote),
                                  15000);
    });
    return true;
}

bool ClipOpener::useModel(const QString& path, bool quiet) {
    auto bundle = ModelBundle::load(path.toStdString());
    if (!bundle.ok()) {
        m_status->reportProblem(tr("Cannot use model"),
                                QString::fromStdString(bundle.error().message), quiet);
        return false;
    }
    // The open clip must suit it; no fallback here: the user chose this model.
    const bool hasMotion = !m_doc->hasSession() || bool(m_doc->session()->clip().speakerMotion);
    auto choice = chooseModelForClip(hasMotion, path.toStdString());
    if (!choice.ok()) {
        m_status->reportProblem(tr("Cannot use model"),
                                QString::fromStdString(choice.error().message), quiet);
        return false;
    }
    if (m_doc->hasSession()) {
        const Clip& clip = m_doc->session()->clip();
        if (!quiet && !m_files->confirmDiscard())
            return false;
        setModelPath(path);
        m_doc->open(clip.sources, path, m_doc->session()->seed(), [this, quiet](const Status& s) {
            if (!s.ok())
                m_status->reportProblem(tr("Cannot use model"),
                                        QString::fromStdString(s.error().message), quiet);
        });
    } else {
        setModelPath(path);
    }
    return true;
}

void ClipOpener::showOpenDialog() {
    OpenClipDialog dialog(m_window);
    if (dialog.exec() != QDialog::Accepted || dialog.mediaPath().isEmpty())
        return;
    auto sources = dialog.sources();
    if (!sources.ok()) {
        m_status->reportProblem(tr("Cannot open clip"),
                                QString::fromStdString(sources.error().message));
        return;
    }
    if (openSources(*sources))
        m_files->addRecent(dialog.mediaPath());
}

void ClipOpener::showOpenProjectDialog() {
    const QString path = QFileDialog::getOpenFileName(m_window, tr("Open project"), QString(),
                                                      tr("Listener Studio project (*.lsproj)"));
    if (!path.isEmpty())
        openClip(path);
}

void ClipOpener::showChooseModelDialog() {
    const QString path = QFileDialog::getOpenFileName(
        m_window, tr("Choose model"), modelsDirectory(), tr("Model bundle (*.lsm)"));
    if (!path.isEmpty())
        useModel(path);
}

void ClipOpener::askNewSeed() {
    if (!m_doc->hasSession())
        return;
    bool ok = false;
    const int seed = QInputDialog::getInt(m_window, tr("New seed"),
                                          tr("Generate the whole clip again from seed:"),
                                          int(m_doc->session()->seed() + 1), 0, 1 << 30, 1, &ok);
    if (ok && m_files->confirmDiscard())
        m_doc->regenerate(uint64_t(seed), [this](const Status& s) {
            if (!s.ok())
                m_status->reportProblem(tr("Cannot generate"),
                                        QString::fromStdString(s.error().message));
        });
}

}  // namespace ls::studio
