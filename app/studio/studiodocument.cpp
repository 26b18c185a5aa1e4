#include "app/studio/studiodocument.h"

#include <sys/resource.h>
#include <unistd.h>

#include <QCoreApplication>
#include <QFileInfo>
#include <QPointer>
#include <QThread>

#include "app/studio/editcommand.h"
#include "core/base/progress.h"
#include "core/session/sessionexport.h"

namespace ls::studio {

namespace {

// Choosing another face: undo and redo swap the document's face path.
class FaceCommand final : public QUndoCommand {
public:
    FaceCommand(StudioDocument& document, QString before, QString after)
        : m_document(document), m_before(std::move(before)), m_after(std::move(after)) {
        setText(
            QObject::tr("Choose face %1")
                .arg(m_after == QLatin1String("proxy") ? m_after : QFileInfo(m_after).fileName()));
    }
    void redo() override { m_document.applyFace(m_after); }
    void undo() override { m_document.applyFace(m_before); }

private:
    StudioDocument& m_document;
    QString m_before, m_after;
};

}  // namespace

void lowerCurrentThreadPriority() {
    // Linux: a nice value per thread. Worker threads (and the torch/OpenMP threads they start,
    // which inherit it) yield the CPU to the GUI thread on this 2-core machine, so playback and
    // input stay smooth while a clip generates. Qt's QThread priorities do nothing under
    // SCHED_OTHER.
    (void)setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 10);
}

StudioDocument::StudioDocument(QObject* parent) : QObject(parent) {
    connect(&m_undo, &QUndoStack::cleanChanged, this,
            [this](bool clean) { Q_EMIT modifiedChanged(!clean && hasSession()); });
}

StudioDocument::~StudioDocument() {
    cancel();
    waitForWorker();
}

void StudioDocument::runWorker(const QString& label, std::function<Status(Progress&)> work,
                               std::function<void(const Status&)> finished) {
    if (m_worker) {
        finished(makeError(ErrorCode::InvalidArgument, "busy: wait for the running job"));
        return;
    }
    QPointer<StudioDocument> self(this);
    m_progress = std::make_shared<CallbackProgress>(
        [self, label](int64_t done, int64_t total, std::string_view stage) {
            const int percent = total > 0 ? int(100 * done / total) : 0;
            const QString text =
                stage.empty() ? label : QString::fromUtf8(stage.data(), int(stage.size()));
            QMetaObject::invokeMethod(
                self,
                [self, percent, text]() {
                    if (self)
                        Q_EMIT self->progressChanged(percent, text);
                },
                Qt::QueuedConnection);
        });
    auto status = std::make_shared<Status>();
    auto progress = m_progress;
    m_worker = QThread::create([work, progress, status]() {
        lowerCurrentThreadPriority();
        *status = work(*progress);
    });
    connect(m_worker, &QThread::finished, this, [this, status, finished]() {
        m_worker->deleteLater();
        m_worker = nullptr;
        m_progress.reset();
        Q_EMIT busyChanged(false);
        finished(*status);
    });
    Q_EMIT busyChanged(true);
    Q_EMIT progressChanged(0, label);
    m_worker->start();
}

void StudioDocument::runJob(const QString& label, std::function<Status(Progress&)> work,
                            std::function<void(const Status&)> done) {
    runWorker(label, std::move(work), [done](const Status& s) {
        if (done)
            done(s);
    });
}

void StudioDocument::waitForWorker() {
    while (m_worker) {
        m_worker->wait();
        // Deliver the finished() signal (which clears m_worker and installs the result).
        QCoreApplication::sendPostedEvents();
        QCoreApplication::processEvents();
    }
}

void StudioDocument::cancel() {
    if (m_progress)
        m_progress->cancel();
}

void StudioDocument::open(const ClipSources& sources, const QString& modelPath, uint64_t seed,
                          std::function<void(const Status&)> done) {
    auto result = std::make_shared<std::unique_ptr<Session>>();
    auto views = std::make_shared<std::shared_ptr<const SessionViews>>();
    const std::string model = modelPath.toStdString();
    runWorker(
        tr("Opening clip"),
        [sources, model, seed, result, views, face = m_viewFace](Progress& progress) -> Status {
            SubProgress loadProgress(progress, 0, 30, 100);
            LS_ASSIGN_OR_RETURN(auto bundle, ModelBundle::load(model));
            LS_ASSIGN_OR_RETURN(Clip clip, Clip::load(sources, loadProgress));
            SubProgress createProgress(progress, 30, 10, 100);
            LS_ASSIGN_OR_RETURN(
                auto session, Session::create(std::make_shared<const Clip>(std::move(clip)), bundle,
                                              model, seed, createProgress));
            SubProgress generateProgress(progress, 40, 60, 100);
            LS_TRY(session->generate(generateProgress));
            if (face)
                *views = std::make_shared<const SessionViews>(computeSessionViews(*session, *face));
            *result = std::move(session);
            return {};
        },
        [this, result, views, done](const Status& status) {
            if (status.ok()) {
                m_session = std::move(*result);
                m_views = *views;
                m_projectPath.clear();
                m_undo.clear();
                Q_EMIT sessionReplaced();
                Q_EMIT modifiedChanged(false);
            }
            if (done)
                done(status);
        });
}

void StudioDocument::openProject(const QString& path, std::function<void(const Status&)> done,
                                 bool asRecovery) {
    auto result = std::make_shared<std::unique_ptr<Session>>();
    auto views = std::make_shared<std::shared_ptr<const SessionViews>>();
    auto face = std::make_shared<std::string>();
    const std::string file = path.toStdString();
    runWorker(
        tr("Opening project"),
        [file, result, face, views, viewFace = m_viewFace](Progress& progress) -> Status {
            LS_ASSIGN_OR_RETURN(Project project, ls::readProject(file));
            *face = project.face;
            auto opened = ls::openProject(project, progress);
            if (!opened.ok())  // name the project, then what in it could not be used
                return Error{opened.error().code, file + ": " + opened.error().message};
            *result = std::move(*opened);
            if (viewFace)
                *views =
                    std::make_shared<const SessionViews>(computeSessionViews(**result, *viewFace));
            return {};
        },
        [this, result, face, views, path, done, asRecovery](const Status& status) {
            if (status.ok()) {
                m_session = std::move(*result);
                m_views = *views;
                m_projectPath = asRecovery ? QString() : path;
                m_undo.clear();
                m_face = QString::fromStdString(*face);
                // A recovered session has unsaved work: keep it marked modified.
                if (asRecovery)
                    m_undo.resetClean();
                Q_EMIT sessionReplaced();
                Q_EMIT modifiedChanged(asRecovery);
            }
            if (done)
                done(status);
        });
}

bool StudioDocument::push(const QString& text, std::function<std::vector<int>(Session&)> op) {
    if (!m_session || m_worker)
        return false;
    m_undo.push(new EditCommand(*this, text, std::move(op)));
    return true;
}

bool StudioDocument::resample(const std::vector<int>& windows) {
    if (windows.empty())
        return false;
    const QString text = windows.size() == 1 ? tr("Resample window %1").arg(windows.front())
                                             : tr("Resample %1 windows").arg(windows.size());
    return push(text, [windows](Session& s) { return s.resample(windows); });
}

bool StudioDocument::resampleAllUnpinned() {
    return push(tr("Resample all unpinned"), [](Session& s) { return s.resampleAllUnpinned(); });
}

bool StudioDocument::setPinned(const std::vector<int>& windows, bool pinned) {
    if (windows.empty())
        return false;
    return push(pinned ? tr("Pin %n window(s)", nullptr, int(windows.size()))
                       : tr("Unpin %n window(s)", nullptr, int(windows.size())),
                [windows, pinned](Session& s) { return s.setPinned(windows, pinned); });
}

bool StudioDocument::togglePinned(const std::vector<int>& windows) {
    if (!m_session || windows.empty())
        return false;
    // Pin all unless every selected window is pinned already.
    bool allPinned = true;
    for (int k : windows)
        if (k >= 0 && k < m_session->windowCount() && !m_session->tokens()[size_t(k)].pinned)
            allPinned = false;
    return setPinned(windows, !allPinned);
}

bool StudioDocument::setToken(int window, int code) {
    return push(tr("Set window %1 to code %2").arg(window).arg(code),
                [window, code](Session& s) { return s.setToken(window, code); });
}

bool StudioDocument::applyTake(int window, const Take& take) {
    return push(tr("Choose a take for window %1").arg(window),
                [window, take](Session& s) { return s.applyTake(window, take); });
}

bool StudioDocument::setSampling(int begin, int end, const SamplingParams& params) {
    return push(tr("Sampling T=%1 top-p=%2 guidance=%3")
                    .arg(params.temperature)
                    .arg(params.topP)
                    .arg(params.guidance),
                [begin, end, params](Session& s) { return s.setSampling(begin, end, params); });
}

Status StudioDocument::save(const QString& path) {
    if (!m_session)
        return makeError(ErrorCode::InvalidArgument, "nothing to save: open a clip first");
    LS_TRY(writeProject(path.toStdString(), projectFromSession(*m_session, m_face.toStdString())));
    m_projectPath = path;
    m_undo.setClean();
    return {};
}

Status StudioDocument::writeAutosave(const QString& path) const {
    if (!m_session)
        return {};
    return writeProject(path.toStdString(), projectFromSession(*m_session, m_face.toStdString()));
}

Status StudioDocument::exportFlameJson(const QString& path) {
    if (!m_session)
        return makeError(ErrorCode::InvalidArgument, "nothing to export: open a clip first");
    return ls::exportFlameJson(*m_session, path.toStdString(), m_face.toStdString());
}

Status StudioDocument::exportNpy(const QString& path) {
    if (!m_session)
        return makeError(ErrorCode::InvalidArgument, "nothing to export: open a clip first");
    return ls::exportL2LNpy(*m_session, path.toStdString());
}

void StudioDocument::setFace(const QString& face) {
    const QString chosen = face.isEmpty() ? QStringLiteral("proxy") : face;
    if (chosen == m_face)
        return;
    if (m_session && !m_worker)
        m_undo.push(new FaceCommand(*this, m_face, chosen));
    else
        applyFace(chosen);
}

void StudioDocument::applyFace(const QString& face) {
    m_face = face;
    Q_EMIT faceChanged(m_face);
}

void StudioDocument::notifyTokensChanged(const std::vector<int>& windows) {
    Q_EMIT tokensChanged(windows);
}

}  // namespace ls::studio
