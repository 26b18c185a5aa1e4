#include "app/studio/studiodocument.h"

#include <algorithm>
#include <numeric>

#include <sys/resource.h>
#include <unistd.h>

#include <QCoreApplication>
#include <QFileInfo>
#include <QPointer>
#include <QThread>

#include "app/studio/editcommand.h"
#include "core/base/memorytuning.h"
#include "core/base/progress.h"
#include "core/face/proxyhead.h"
#include "core/session/sessionexport.h"

namespace ls::studio {

namespace {

// Windows a clip opens with before the rest generates in the background (about 68 s).
constexpr int kHeadWindows = 256;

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
    openSession(sources, nullptr, nullptr, modelPath, seed, std::move(done));
}

void StudioDocument::regenerate(uint64_t seed, std::function<void(const Status&)> done) {
    if (!m_session) {
        if (done)
            done(makeError(ErrorCode::InvalidArgument, "nothing to generate: open a clip first"));
        return;
    }
    // The same clip and model: reuse them rather than decode and load them again (and hold two
    // copies of a long clip while the new performance generates).
    openSession(m_session->clip().sources, m_session->sharedClip(), m_session->sharedBundle(),
                QString::fromStdString(m_session->modelPath()), seed, std::move(done));
}

void StudioDocument::openSession(const ClipSources& sources, std::shared_ptr<const Clip> loaded,
                                 std::shared_ptr<const ModelBundle> loadedBundle,
                                 const QString& modelPath, uint64_t seed,
                                 std::function<void(const Status&)> done) {
    auto result = std::make_shared<std::unique_ptr<Session>>();
    auto views = std::make_shared<std::shared_ptr<const SessionViews>>();
    const std::string model = modelPath.toStdString();
    runWorker(
        tr("Opening clip"),
        [sources, loaded, loadedBundle, model, seed, result, views,
         face = m_viewFace](Progress& progress) -> Status {
            SubProgress loadProgress(progress, 0, 30, 100);
            std::shared_ptr<const ModelBundle> bundle = loadedBundle;
            if (!bundle) {
                LS_ASSIGN_OR_RETURN(bundle, ModelBundle::load(model));
            }
            std::shared_ptr<const Clip> clip = loaded;
            if (!clip) {
                LS_ASSIGN_OR_RETURN(Clip c, Clip::load(sources, loadProgress));
                clip = std::make_shared<const Clip>(std::move(c));
                releaseFreeMemory();  // the decoder's and a large JSON track's scratch
            }
            SubProgress createProgress(progress, 30, 10, 100);
            // A long clip opens with its first windows; the rest follows in the background
            // (continueGeneration) while the user already plays and scrubs.
            LS_ASSIGN_OR_RETURN(auto session, Session::create(clip, bundle, model, seed,
                                                              createProgress, kHeadWindows));
            releaseFreeMemory();  // the audio features' scratch
            SubProgress generateProgress(progress, 40, 60, 100);
            LS_TRY(session->generate(generateProgress));
            if (face)
                *views = std::make_shared<const SessionViews>(computeSessionViews(
                    *session, *face, session->readyWindows() == session->windowCount()));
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
            if (status.ok())
                continueGeneration();
        });
}

bool StudioDocument::generationPending() const {
    return m_session && m_session->readyWindows() < m_session->windowCount();
}

void StudioDocument::continueGeneration() {
    if (!generationPending() || m_worker)
        return;
    std::shared_ptr<GeneratorTail> tail(m_session->takeTail().release());
    auto clip = m_session->sharedClip();
    auto cues = std::make_shared<std::vector<SpeechCue>>();
    const bool needCues = m_views && !m_views->cuesFound;
    const Session* session = m_session.get();
    runWorker(
        tr("Generating the rest of the clip"),
        [tail, clip, cues, needCues](Progress& progress) -> Status {
            SubProgress generate(progress, 0, needCues ? 85 : 100, 100);
            LS_TRY(tail->run(generate));
            if (needCues)
                *cues = findCues(*clip);
            releaseFreeMemory();  // the encoder's batches
            return {};
        },
        [this, tail, cues, needCues, session](const Status& status) {
            if (m_session.get() != session)
                return;
            const std::vector<int> changed = m_session->finishTail(std::move(*tail));
            releaseFreeMemory();  // the tail's copy of the track
            if (status.ok() && needCues && m_views) {
                auto views = std::make_shared<SessionViews>(*m_views);
                views->cues = std::move(*cues);
                views->cuesFound = true;
                m_views = std::move(views);
            }
            if (!changed.empty())
                Q_EMIT tokensChanged(changed);
            if (status.ok() && needCues)
                Q_EMIT cuesFound();
            Q_EMIT generationPendingChanged(generationPending());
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

bool StudioDocument::edit(const QString& text, EditOperation op) {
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
    return edit(text, [windows](Session& s) { return s.resample(windows); });
}

bool StudioDocument::resampleAllUnpinned() {
    return edit(tr("Resample all unpinned"), [](Session& s) { return s.resampleAllUnpinned(); });
}

bool StudioDocument::setPinned(const std::vector<int>& windows, bool pinned) {
    if (windows.empty())
        return false;
    return edit(pinned ? tr("Pin %n window(s)", nullptr, int(windows.size()))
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
    return edit(tr("Set window %1 to code %2").arg(window).arg(code),
                [window, code](Session& s) { return s.setToken(window, code); });
}

bool StudioDocument::applyTake(int window, const Take& take) {
    return edit(tr("Choose a take for window %1").arg(window),
                [window, take](Session& s) { return s.applyTake(window, take); });
}

EditOperation StudioDocument::adjustmentsOperation(std::vector<MotionAdjustment> adjustments) {
    return [adjustments = std::move(adjustments)](Session& s) {
        auto changed = s.setAdjustments(adjustments);
        return changed.ok() ? *changed : std::vector<int>{};
    };
}

bool StudioDocument::beginLiveEdit() {
    if (!m_session || m_worker)
        return false;
    m_liveBefore = m_session->state();
    return true;
}

bool StudioDocument::liveEdit(const EditOperation& operation) {
    if (!m_session || m_worker || !m_liveBefore)
        return false;
    Q_EMIT tokensChanged(operation(*m_session));
    return true;
}

void StudioDocument::commitLiveEdit(const QString& text) {
    if (!m_session || !m_liveBefore)
        return;
    TrackState before = std::move(*m_liveBefore);
    m_liveBefore.reset();
    TrackState after = m_session->state();
    if (after.tokens == before.tokens && after.sampling == before.sampling &&
        after.adjustments == before.adjustments)
        return;
    m_undo.push(new EditCommand(*this, text, std::move(before), std::move(after)));
}

void StudioDocument::cancelLiveEdit() {
    if (!m_session || !m_liveBefore)
        return;
    auto restored = m_session->restore(*m_liveBefore);
    m_liveBefore.reset();
    Q_EMIT tokensChanged(restored.ok() ? *restored : std::vector<int>{});
}

bool StudioDocument::setSampling(int begin, int end, const SamplingParams& params) {
    return edit(tr("Sampling T=%1 top-p=%2 guidance=%3")
                    .arg(params.temperature)
                    .arg(params.topP)
                    .arg(params.guidance),
                [begin, end, params](Session& s) { return s.setSampling(begin, end, params); });
}

QString steeringText(const std::array<double, kIntents>& strengths) {
    QStringList parts;
    for (int i = 0; i < kIntents; ++i)
        if (strengths[size_t(i)] != 0.0)
            parts << QStringLiteral("%1 %2%3")
                         .arg(QString::fromLatin1(kIntentNames[i]))
                         .arg(strengths[size_t(i)] > 0 ? "+" : "")
                         .arg(strengths[size_t(i)], 0, 'f', 1);
    return parts.join(QStringLiteral(", "));
}

EditOperation StudioDocument::steerOperation(int begin, int end,
                                             const std::array<double, kIntents>& strengths,
                                             bool redraw) {
    return [begin, end, strengths, redraw](Session& s) {
        const int from = std::clamp(begin, 0, s.windowCount());
        const int to = std::clamp(end, from, s.windowCount());
        std::vector<int> changed;
        // Runs of equal settings keep their own temperature, top-p and guidance.
        for (int k = from; k < to;) {
            SamplingParams p = s.sampling(k);
            int e = k + 1;
            while (e < to && s.sampling(e) == p)
                ++e;
            p.steer = strengths;
            const std::vector<int> c = s.setSampling(k, e, p);
            changed.insert(changed.end(), c.begin(), c.end());
            k = e;
        }
        if (redraw && to > from) {
            std::vector<int> windows(size_t(to - from));
            std::iota(windows.begin(), windows.end(), from);
            const std::vector<int> c = s.resample(windows);
            changed.insert(changed.end(), c.begin(), c.end());
        }
        std::sort(changed.begin(), changed.end());
        changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
        return changed;
    };
}

QString StudioDocument::clipDescription() const {
    if (!m_session)
        return {};
    const Clip& c = m_session->clip();
    return tr("%1: %2 s, %3 windows%4%5")
        .arg(QString::fromStdString(c.name()))
        .arg(c.durationSeconds(), 0, 'f', 2)
        .arg(m_session->windowCount())
        .arg(c.speakerMotion ? tr(", speaker motion") : QString())
        .arg(c.groundTruth ? tr(", ground truth") : QString());
}

std::optional<MotionFrame> StudioDocument::previewTake(int window, const Take& take) {
    if (!m_session || m_worker || window < 0 || window >= m_session->windowCount())
        return std::nullopt;
    const TrackState before = m_session->state();
    m_session->applyTake(window, take);
    const int frame =
        std::clamp(window * kWindowFrames + kWindowFrames / 2, 0, m_session->frameCount() - 1);
    const MotionFrame row = m_session->motion().data().row(frame);
    (void)m_session->restore(before);
    return row;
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

Status StudioDocument::checkWholeClip() const {
    if (!m_session)
        return makeError(ErrorCode::InvalidArgument, "nothing to export: open a clip first");
    if (generationPending())
        return makeError(ErrorCode::InvalidArgument,
                         "windows " + std::to_string(m_session->readyWindows()) + "-" +
                             std::to_string(m_session->windowCount() - 1) +
                             " of the clip are not generated yet" +
                             (m_worker ? ": wait for the background generation to finish"
                                       : ": use Generate > Generate the Rest first"));
    return {};
}

Status StudioDocument::exportFlameJson(const QString& path) {
    LS_TRY(checkWholeClip());
    return ls::exportFlameJson(*m_session, path.toStdString(), m_face.toStdString());
}

Status StudioDocument::exportNpy(const QString& path) {
    LS_TRY(checkWholeClip());
    return ls::exportL2LNpy(*m_session, path.toStdString());
}

std::shared_ptr<const FaceModel> StudioDocument::exportFace() const {
    return m_viewFace ? m_viewFace : std::make_shared<ProxyHead>();
}

Status StudioDocument::exportGltf(const QString& path) {
    LS_TRY(checkWholeClip());
    const std::shared_ptr<const FaceModel> face = exportFace();
    const std::string source = face->name() == "proxy" ? "proxy" : m_face.toStdString();
    LS_TRY(ls::exportGltf(*m_session, path.toStdString(), *face, source));
    return {};
}

Status StudioDocument::exportLiveLinkCsv(const QString& path) {
    LS_TRY(checkWholeClip());
    return ls::exportLiveLinkCsv(*m_session, path.toStdString(), *exportFace());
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
