#include "app/studio/mainwindow.h"

#include <QAbstractButton>
#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QFileInfo>
#include <QKeySequence>
#include <QMenuBar>
#include <QMimeData>
#include <QPainter>
#include <QSettings>
#include <QSplitter>
#include <QTimer>
#include <QUndoStack>
#include <QVBoxLayout>

#include "app/studio/clipopener.h"
#include "app/studio/codebookatlas.h"
#include "app/studio/codebookpanel.h"
#include "app/studio/cueviews.h"
#include "app/studio/helpdialogs.h"
#include "app/studio/listenerview.h"
#include "app/studio/playback.h"
#include "app/studio/projectfiles.h"
#include "app/studio/recovery.h"
#include "app/studio/speakervideo.h"
#include "app/studio/studiodocument.h"
#include "app/studio/studiostatusbar.h"
#include "app/studio/synchronyview.h"
#include "app/studio/takespanel.h"
#include "app/studio/windoweditor.h"
#include "widgets/codebook/codebookdock.h"
#include "widgets/common/timeaxis.h"
#include "widgets/mesh/meshview.h"
#include "widgets/plots/synchronyplots.h"
#include "widgets/timeline/timelinepanel.h"
#include "widgets/timeline/tokentimeline.h"
#include "widgets/transport/transportbar.h"
#include "widgets/video/videoview.h"
#include "widgets/waveform/waveformview.h"

namespace ls::studio {

namespace {

constexpr int kPlayheadHz = 15;  // timeline playhead updates while playing

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
    setWindowTitle(QStringLiteral("Listener Studio"));
    setAcceptDrops(true);
    resize(1440, 900);
    m_doc = new StudioDocument(this);
    m_playback = new Playback(this);
    m_status = new StudioStatusBar(m_doc, this);
    setStatusBar(m_status);
    buildWidgets();
    // Single-key shortcuts (Space, R, P, T, ...) must reach the window: buttons never take the
    // keyboard focus, the token row does.
    for (QAbstractButton* b : m_transport->findChildren<QAbstractButton*>())
        b->setFocusPolicy(Qt::NoFocus);
    m_timeline->tokens()->setFocus();
    m_files = new ProjectFiles(m_doc, m_listener, m_video, m_status, this);
    m_opener = new ClipOpener(m_doc, m_files, m_listener, m_status, this);
    m_recovery = new Recovery(m_doc, m_status, this);
    buildActions();
    buildMenus();
    connectWidgets();
    updateActions();
    updateTitle();
    // The layout (window size, docks, splitters) is remembered between runs.
    {
        QSettings settings;
        restoreGeometry(settings.value(QStringLiteral("window/geometry")).toByteArray());
        restoreState(settings.value(QStringLiteral("window/state")).toByteArray());
    }
    m_status->showMessage(
        tr("Open a speaker clip with File > Open Clip (Ctrl+O), or drop one "
           "here"));
    QTimer::singleShot(0, m_recovery, &Recovery::offerLeftovers);
}

MainWindow::~MainWindow() {
    m_doc->cancel();
    m_doc->waitForWorker();
}

void MainWindow::buildWidgets() {
    m_axis = new widgets::TimeAxis(this);
    m_axis->setWindowFrames(kWindowFrames);
    // The listener view first: it shows a new session's face before the others measure on it.
    m_listener = new ListenerView(m_doc, m_playback, m_status, this);
    m_video = new SpeakerVideo(m_doc, m_playback, m_status, this);
    m_transport = new widgets::TransportBar(this);
    m_timeline = new widgets::TimelinePanel(m_axis, this);
    m_synchrony = new SynchronyView(m_doc, m_listener, m_axis, this);
    m_editor = new WindowEditor(m_doc, m_axis, m_timeline, m_transport, m_playback, m_listener,
                                m_status, this);
    m_codebook =
        new CodebookPanel(m_doc, m_listener, m_timeline->tokens(), m_playback, m_status, this);

    auto* views = new QSplitter(Qt::Horizontal, this);
    views->addWidget(m_video->view());
    views->addWidget(m_listener->mesh());
    views->setStretchFactor(0, 1);
    views->setStretchFactor(1, 1);

    auto* lower = new QWidget(this);
    auto* lowerLayout = new QVBoxLayout(lower);
    lowerLayout->setContentsMargins(0, 0, 0, 0);
    lowerLayout->setSpacing(2);
    lowerLayout->addWidget(m_transport);
    lowerLayout->addWidget(m_timeline);

    auto* main = new QSplitter(Qt::Vertical, this);
    main->addWidget(views);
    main->addWidget(lower);
    main->addWidget(m_synchrony->plots());
    main->setStretchFactor(0, 4);
    main->setStretchFactor(1, 0);
    main->setStretchFactor(2, 3);
    main->setSizes({360, 170, 330});
    setCentralWidget(main);

    auto* takesDock = new QDockWidget(tr("Takes"), this);
    takesDock->setObjectName(QStringLiteral("takesDock"));
    takesDock->setWidget(m_editor->takesPanel());
    addDockWidget(Qt::RightDockWidgetArea, takesDock);
    auto* codebookDock = new QDockWidget(tr("Codebook"), this);
    codebookDock->setObjectName(QStringLiteral("codebookDock"));
    codebookDock->setWidget(m_codebook->dock());
    addDockWidget(Qt::RightDockWidgetArea, codebookDock);
    tabifyDockWidget(takesDock, codebookDock);
    takesDock->raise();
    resizeDocks({takesDock}, {400}, Qt::Horizontal);
}

void MainWindow::buildActions() {
    auto add = [this](const QKeySequence& key, auto slot) {
        auto* a = new QAction(this);
        a->setShortcut(key);
        a->setShortcutContext(Qt::WindowShortcut);
        connect(a, &QAction::triggered, this, slot);
        addAction(a);
        return a;
    };
    auto sessionAction = [this, &add](const QString& text, const QKeySequence& key, auto slot) {
        QAction* a = add(key, slot);
        a->setText(text);
        m_sessionActions.push_back(a);
        return a;
    };
    WindowEditor* e = m_editor;
    sessionAction(tr("&Resample Selection"), QKeySequence(Qt::Key_R),
                  [e]() { e->resampleSelection(); });
    sessionAction(tr("&Pin / Unpin Selection"), QKeySequence(Qt::Key_P),
                  [e]() { e->togglePinSelection(); });
    sessionAction(tr("&Takes for Window"), QKeySequence(Qt::Key_T), [e]() {
        const QList<int> sel = e->selection();
        if (!sel.isEmpty())
            e->openTakes(sel.front());
    });
    sessionAction(tr("Set &Token..."), QKeySequence(Qt::Key_K), [e]() { e->setTokenByHand(); });
    sessionAction(tr("Resample &All Unpinned"), QKeySequence(Qt::CTRL | Qt::Key_R),
                  [this]() { m_doc->resampleAllUnpinned(); });
    sessionAction(tr("&Steer Selection..."), QKeySequence(Qt::Key_S),
                  [e]() { e->steerSelection(); });
    sessionAction(tr("&Intensity and Smoothing..."), QKeySequence(Qt::Key_I),
                  [e]() { e->adjustSelection(); });
    sessionAction(tr("&Clear Intensity and Smoothing"), QKeySequence(Qt::SHIFT | Qt::Key_I),
                  [e]() { e->clearSelectionAdjustments(); });
    for (int i = 0; i < 9; ++i)
        add(QKeySequence(Qt::Key_1 + i), [e, i]() { e->chooseTake(i); });
    add(QKeySequence(Qt::Key_Space), [this]() { m_playback->togglePlay(); });
    add(QKeySequence(Qt::Key_Left), [e]() { e->stepFrames(-1); });
    add(QKeySequence(Qt::Key_Right), [e]() { e->stepFrames(1); });
    add(QKeySequence(Qt::SHIFT | Qt::Key_Left), [e]() { e->stepWindows(-1); });
    add(QKeySequence(Qt::SHIFT | Qt::Key_Right), [e]() { e->stepWindows(1); });
    add(QKeySequence(Qt::Key_Home), [this]() { m_playback->seek(0); });
    add(QKeySequence(Qt::Key_End), [this]() { m_playback->seek(m_playback->frameCount() - 1); });
    add(QKeySequence(Qt::Key_L), [this]() {
        m_editor->setLooping(!m_playback->isLooping());
        m_transport->setLoopEnabled(m_playback->isLooping());
    });
}

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(tr("&Open Clip..."), QKeySequence::Open, m_opener, &ClipOpener::showOpenDialog);
    file->addAction(tr("Open &Project..."), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_O),
                    m_opener, &ClipOpener::showOpenProjectDialog);
    file->addMenu(m_files->recentMenu());
    file->addSeparator();
    m_sessionActions << file->addAction(tr("&Save Project"), QKeySequence::Save, this,
                                        [this]() { m_files->save(false); });
    m_sessionActions << file->addAction(tr("Save Project &As..."), QKeySequence::SaveAs, this,
                                        [this]() { m_files->save(true); });
    file->addSeparator();
    m_sessionActions << file->addAction(tr("&Export FLAME JSON..."),
                                        QKeySequence(Qt::CTRL | Qt::Key_E), m_files,
                                        &ProjectFiles::exportFlame);
    m_sessionActions << file->addAction(tr("Export L2L &npy..."), m_files,
                                        &ProjectFiles::exportNpy);
    m_sessionActions << file->addAction(tr("Export &glTF..."),
                                        QKeySequence(Qt::CTRL | Qt::ALT | Qt::Key_E), m_files,
                                        &ProjectFiles::exportGltf);
    m_sessionActions << file->addAction(tr("Export ARKit / Live Link Face &CSV..."), m_files,
                                        &ProjectFiles::exportLiveLinkCsv);
    m_sessionActions << file->addAction(tr("Export &MP4 Video..."),
                                        QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_E), m_files,
                                        &ProjectFiles::exportVideo);
    file->addSeparator();
    file->addAction(tr("Choose &Model..."), m_opener, &ClipOpener::showChooseModelDialog);
    file->addAction(tr("Choose &Face..."), m_listener, &ListenerView::showChooseFaceDialog);
    file->addSeparator();
    QAction* quit = file->addAction(tr("&Quit"), qApp, &QApplication::closeAllWindows);
    quit->setShortcut(QKeySequence::Quit);

    QMenu* edit = menuBar()->addMenu(tr("&Edit"));
    QAction* undo = m_doc->undoStack()->createUndoAction(this, tr("&Undo"));
    undo->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Z));
    QAction* redo = m_doc->undoStack()->createRedoAction(this, tr("&Redo"));
    redo->setShortcuts(
        {QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), QKeySequence(Qt::CTRL | Qt::Key_Y)});
    edit->addAction(undo);
    edit->addAction(redo);
    edit->addSeparator();
    for (int i = 0; i < 5; ++i)  // resample, pin, takes, set token, resample all
        edit->addAction(m_sessionActions[i]);
    edit->addSeparator();
    for (int i = 5; i < 8; ++i)  // steer, intensity and smoothing, clear them
        edit->addAction(m_sessionActions[i]);

    QMenu* generate = menuBar()->addMenu(tr("&Generate"));
    m_sessionActions << generate->addAction(tr("New &Seed..."), m_opener, &ClipOpener::askNewSeed);
    m_generateRestAction =
        generate->addAction(tr("Generate the &Rest"), m_doc, &StudioDocument::continueGeneration);
    m_generateRestAction->setToolTip(
        tr("Generate the part of a long clip whose background generation was cancelled"));

    QMenu* view = menuBar()->addMenu(tr("&View"));
    QAction* heatmap = view->addAction(tr("Probability &Heatmap"));
    heatmap->setCheckable(true);
    heatmap->setChecked(m_timeline->isHeatmapVisible());
    connect(heatmap, &QAction::toggled, m_timeline, &widgets::TimelinePanel::setHeatmapVisible);
    QAction* ghost = view->addAction(tr("&Ground-Truth Ghost"));
    ghost->setCheckable(true);
    ghost->setShortcut(QKeySequence(Qt::Key_G));
    connect(ghost, &QAction::toggled, m_listener, &ListenerView::setGhostVisible);
    view->addAction(tr("&Frame the Head"), QKeySequence(Qt::Key_F), meshView(),
                    &widgets::MeshView::frameHead);
    view->addAction(tr("&Reset 3D View"), meshView(), &widgets::MeshView::resetView);
    view->addAction(tr("Show &Whole Clip"), m_axis, &widgets::TimeAxis::showAll);
    view->addSeparator();
    for (QDockWidget* d : findChildren<QDockWidget*>())
        view->addAction(d->toggleViewAction());

    QMenu* help = menuBar()->addMenu(tr("&Help"));
    help->addAction(tr("&Keyboard Shortcuts"), this, [this]() { showKeyboardShortcuts(this); });
    help->addAction(tr("&About Listener Studio"), this, [this]() { showAboutStudio(this); });
}

void MainWindow::connectWidgets() {
    connect(m_doc, &StudioDocument::sessionReplaced, this, &MainWindow::onSessionReplaced);
    connect(m_doc, &StudioDocument::generationPendingChanged, this, [this](bool pending) {
        updateActions();
        if (pending && m_doc->hasSession())
            m_status->showMessage(
                tr("Windows %1-%2 are not generated yet (shown at rest): Generate > Generate the "
                   "Rest")
                    .arg(m_doc->session()->readyWindows())
                    .arg(m_doc->session()->windowCount() - 1),
                15000);
    });
    connect(m_doc, &StudioDocument::modifiedChanged, this, &MainWindow::updateTitle);
    connect(m_doc, &StudioDocument::busyChanged, this, &MainWindow::updateActions);
    connect(m_files, &ProjectFiles::saved, this, &MainWindow::updateTitle);
    connect(m_files, &ProjectFiles::openRequested, this, [this](const QString& p) { openClip(p); });
    connect(m_recovery, &Recovery::recovered, m_listener, &ListenerView::reportFaceProblem);
    connect(m_synchrony, &SynchronyView::cuesChanged, this, [this]() {
        m_timeline->waveform()->setCueMarkers(cueMarkers(m_synchrony->cues(), kDefaultFps));
    });

    connect(m_playback, &Playback::frameChanged, this, &MainWindow::onFrame);
    connect(m_playback, &Playback::playingChanged, this, [this](bool playing) {
        if (!playing)
            m_axis->setPlayheadFrame(m_playback->frame());
    });
    connect(m_playback, &Playback::playingChanged, m_transport, &widgets::TransportBar::setPlaying);
    connect(m_transport, &widgets::TransportBar::playPauseRequested, m_playback,
            &Playback::togglePlay);
    connect(m_transport, &widgets::TransportBar::jumpToStartRequested, this,
            [this]() { m_playback->seek(0); });
    connect(m_transport, &widgets::TransportBar::jumpToEndRequested, this,
            [this]() { m_playback->seek(m_playback->frameCount() - 1); });
    connect(m_timeline, &widgets::TimelinePanel::seekRequested, m_playback, &Playback::seek);
    connect(m_synchrony->plots(), &widgets::SynchronyPlots::seekRequested, m_playback,
            &Playback::seek);
}

bool MainWindow::openClip(const QString& path, bool quiet) {
    return m_opener->openClip(path, quiet);
}

bool MainWindow::openSources(const ClipSources& sources, bool quiet) {
    return m_opener->openSources(sources, quiet);
}

bool MainWindow::useModel(const QString& path, bool quiet) {
    return m_opener->useModel(path, quiet);
}

void MainWindow::setModelPath(const QString& path) {
    m_opener->setModelPath(path);
}

QString MainWindow::modelPath() const {
    return m_opener->modelPath();
}

bool MainWindow::useFace(const QString& path, bool quiet) {
    return m_listener->useFace(path, quiet);
}

QString MainWindow::faceName() const {
    return m_listener->faceName();
}

void MainWindow::recoverUnsavedWork(const QString& autosavePath, bool quiet) {
    m_recovery->recover(autosavePath, quiet);
}

bool MainWindow::exportVideoTo(const QString& path, bool quiet) {
    return m_files->exportVideoTo(path, quiet);
}

void MainWindow::previewCode(int code) {
    m_codebook->previewCode(code);
}

bool MainWindow::isPreviewingCode() const {
    return m_codebook->isPreviewing();
}

void MainWindow::selectWindows(const QList<int>& windows) {
    m_editor->selectWindows(windows);
}

void MainWindow::openTakes(int window) {
    m_editor->openTakes(window);
}

widgets::MeshView* MainWindow::meshView() const {
    return m_listener->mesh();
}

widgets::SynchronyPlots* MainWindow::synchronyPlots() const {
    return m_synchrony->plots();
}

TakesPanel* MainWindow::takesPanel() const {
    return m_editor->takesPanel();
}

widgets::CodebookDock* MainWindow::codebookDock() const {
    return m_codebook->dock();
}

CodebookAtlasBuilder* MainWindow::atlasBuilder() const {
    return m_codebook->builder();
}

QString MainWindow::lastError() const {
    return m_status->lastProblem();
}

QString MainWindow::clipDescription() const {
    return m_doc->clipDescription();
}

double MainWindow::longestStallMs() const {
    return m_status->longestStallMs();
}

void MainWindow::resetStallMeter() {
    m_status->resetStallMeter();
}

QPixmap MainWindow::screenshot() {
    QPixmap shot = grab();
    widgets::MeshView* mesh = meshView();
    if (mesh->isVisible()) {
        QPainter painter(&shot);
        painter.drawImage(mesh->mapTo(this, QPoint(0, 0)), mesh->grabFramebuffer());
    }
    return shot;
}

void MainWindow::waitUntilIdle() {
    m_doc->waitForWorker();
    QApplication::processEvents();
}

void MainWindow::onSessionReplaced() {
    // ListenerView, SpeakerVideo, SynchronyView, WindowEditor and CodebookPanel took the new
    // session already (they were connected first); here the clock, time axis, transport and
    // waveform.
    Session* s = m_doc->session();
    const Clip& clip = s->clip();
    m_playback->setClip(clip.audio.samples, clip.audio.sampleRate, s->frameCount(), kDefaultFps);
    m_axis->setFps(kDefaultFps);
    m_axis->setFrameCount(s->frameCount());
    m_axis->clearSelection();
    m_axis->clearLoopRange();
    m_axis->showAll();
    m_transport->setFps(kDefaultFps);
    m_transport->setFrameCount(s->frameCount());
    m_transport->setSeed(s->seed());
    m_transport->blockSignals(true);
    m_transport->setTemperature(s->sampling(0).temperature);
    m_transport->setTopP(s->sampling(0).topP);
    m_transport->setGuidance(s->sampling(0).guidance);
    m_transport->setGuidanceAvailable(s->bundle().config().predictor.hasNullSpeaker());
    m_transport->blockSignals(false);
    // The worker that opened the session built the waveform pyramid.
    if (const auto views = m_doc->views(); views && views->waveform)
        m_timeline->waveform()->setWaveform(views->waveform);
    else
        m_timeline->waveform()->setAudio(clip.audio);
    onFrame(0);
    updateActions();
    updateTitle();
    m_status->showMessage(tr("Opened %1").arg(m_doc->clipDescription()), 5000);
}

void MainWindow::onFrame(int frame) {
    // While playing, the timeline's playhead (waveform, token row, heatmap, ruler, plots) moves
    // at most kPlayheadHz times a second: each move dirties strips across the whole window,
    // which Qt re-uploads for its GL composition (with the 3D view in the window), and that
    // costs more 3D frames than the smoother playhead is worth. Seeks and pauses are exact.
    if (!m_playback->isPlaying() || !m_playheadClock.isValid() ||
        m_playheadClock.elapsed() >= 1000 / kPlayheadHz) {
        m_playheadClock.start();
        m_axis->setPlayheadFrame(frame);
    }
    m_transport->setPosition(frame);
    m_status->setFrameRate(m_playback->isPlaying()
                               ? tr("%1 fps").arg(meshView()->measuredFps(), 0, 'f', 0)
                               : QString());
}

void MainWindow::updateTitle() {
    QString name = tr("Listener Studio");
    if (m_doc->hasSession()) {
        const QString project = m_doc->projectPath().isEmpty()
                                    ? QString::fromStdString(m_doc->session()->clip().name())
                                    : QFileInfo(m_doc->projectPath()).fileName();
        name = tr("%1%2 - Listener Studio").arg(project, m_doc->isModified() ? "*" : "");
    }
    setWindowTitle(name);
}

void MainWindow::updateActions() {
    const bool ready = m_doc->hasSession() && !m_doc->isBusy();
    for (QAction* a : m_sessionActions)
        a->setEnabled(ready);
    m_generateRestAction->setEnabled(ready && m_doc->generationPending());
}

void MainWindow::closeEvent(QCloseEvent* event) {
    if (!m_files->confirmDiscard()) {
        event->ignore();
        return;
    }
    m_doc->cancel();
    atlasBuilder()->cancel();
    m_doc->waitForWorker();
    m_recovery->removeOwnAutosave();
    QSettings settings;
    settings.setValue(QStringLiteral("window/geometry"), saveGeometry());
    settings.setValue(QStringLiteral("window/state"), saveState());
    event->accept();
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
    if (event->mimeData()->hasUrls())
        event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event) {
    const auto urls = event->mimeData()->urls();
    if (!urls.isEmpty() && urls.front().isLocalFile())
        openClip(urls.front().toLocalFile());
}

}  // namespace ls::studio
