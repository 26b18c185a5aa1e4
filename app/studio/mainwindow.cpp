#include "app/studio/mainwindow.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <QAbstractButton>
#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QCryptographicHash>
#include <QDateTime>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDir>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QInputDialog>
#include <QKeySequence>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QPainter>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTimer>
#include <QToolBar>
#include <QToolButton>
#include <QUndoStack>
#include <QVBoxLayout>

#include "app/studio/codebookatlas.h"
#include "app/studio/cueviews.h"
#include "app/studio/playback.h"
#include "app/studio/sessionviews.h"
#include "app/studio/studiodocument.h"
#include "app/studio/takespanel.h"
#include "core/base/rng.h"
#include "core/face/facemeasures.h"
#include "core/face/flamemodel.h"
#include "core/face/proxyhead.h"
#include "core/media/mediainfo.h"
#include "core/metrics/synchrony.h"
#include "core/motion/flamejson.h"
#include "core/render/performancevideo.h"
#include "core/session/modelchoice.h"
#include "core/session/project.h"
#include "core/session/sessionexport.h"
#include "core/track/speakertracker.h"
#include "widgets/codebook/codebookdock.h"
#include "widgets/common/timeaxis.h"
#include "widgets/mesh/meshview.h"
#include "widgets/plots/rollingpearson.h"
#include "widgets/plots/synchronyplots.h"
#include "widgets/timeline/probabilityheatmap.h"
#include "widgets/timeline/timelinepanel.h"
#include "widgets/timeline/tokentimeline.h"
#include "widgets/transport/transportbar.h"
#include "widgets/video/videoview.h"
#include "widgets/waveform/waveformview.h"

namespace ls::studio {

namespace {

constexpr int kTopAlternatives = 5;
constexpr int kTakeCount = 4;
constexpr int kRollingWindow = 90;  // frames (3 s) for the rolling PCC
constexpr int kMaxLag = 60;         // TLCC lags, frames
constexpr int kPlayheadHz = 15;     // timeline playhead updates while playing
// A tracked video whose face was found in fewer frames than this opens without the track.
constexpr double kMinTrackCoverage = 0.5;

QString modelsDir() {
    if (const QByteArray env = qgetenv("LS_MODELS_DIR"); !env.isEmpty())
        return QString::fromLocal8Bit(env);
    const QString installed =
        QApplication::applicationDirPath() + "/../share/listener-studio/models";
    if (QFileInfo::exists(installed + "/studio.lsm"))
        return installed;
    return QStringLiteral(LS_MODELS_DIR);
}

QString firstExisting(const QString& dir, const QStringList& names) {
    for (const QString& n : names)
        if (QFileInfo::exists(dir + "/" + n))
            return dir + "/" + n;
    return {};
}

std::vector<widgets::TokenAlternative> topAlternatives(const std::vector<float>& p, int n) {
    std::vector<int> idx(p.size());
    for (size_t i = 0; i < idx.size(); ++i)
        idx[i] = int(i);
    const int k = std::min<int>(n, int(idx.size()));
    std::partial_sort(idx.begin(), idx.begin() + k, idx.end(),
                      [&](int a, int b) { return p[size_t(a)] > p[size_t(b)]; });
    std::vector<widgets::TokenAlternative> out;
    for (int i = 0; i < k; ++i)
        out.push_back({idx[size_t(i)], p[size_t(idx[size_t(i)])]});
    return out;
}

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
    setWindowTitle(QStringLiteral("Listener Studio"));
    setAcceptDrops(true);
    resize(1440, 900);
    m_doc = new StudioDocument(this);
    m_playback = new Playback(this);
    m_face = std::make_shared<ProxyHead>();
    m_doc->setViewFace(m_face);
    const QString dir = modelsDir();
    m_modelPath = dir + "/studio.lsm";
    m_audioModelPath = dir + "/studio-audio.lsm";
    buildWidgets();
    // Single-key shortcuts (Space, R, P, T, ...) must reach the window: buttons never take the
    // keyboard focus, the token row does.
    for (QAbstractButton* b : m_transport->findChildren<QAbstractButton*>())
        b->setFocusPolicy(Qt::NoFocus);
    m_timeline->tokens()->setFocus();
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
    statusBar()->showMessage(
        tr("Open a speaker clip with File > Open Clip (Ctrl+O), or drop one "
           "here"));

    // Autosave for crash recovery: one file per running studio, removed on a clean exit.
    QDir().mkpath(QString::fromStdString(recoveryDirectory()));
    m_autosavePath = QString::fromStdString(recoveryDirectory()) +
                     QStringLiteral("/studio-%1%2")
                         .arg(QApplication::applicationPid())
                         .arg(QString::fromLatin1(kProjectExtension));
    m_autosaveTimer = new QTimer(this);
    // LS_AUTOSAVE_MS shortens the interval (the crash-recovery test kills a studio mid-edit).
    const int autosaveMs = qEnvironmentVariableIntValue("LS_AUTOSAVE_MS");
    m_autosaveTimer->setInterval(autosaveMs > 0 ? autosaveMs : 30000);
    connect(m_autosaveTimer, &QTimer::timeout, this, &MainWindow::autosave);
    m_autosaveTimer->start();

    // GUI-thread stall meter: a 10 ms timer that notes how late it fires.
    m_logStalls = qEnvironmentVariableIsSet("LS_PROFILE");
    m_stallTimer = new QTimer(this);
    m_stallTimer->setInterval(10);
    connect(m_stallTimer, &QTimer::timeout, this, [this]() {
        const qint64 now = QDateTime::currentMSecsSinceEpoch();
        if (m_lastTick > 0)
            m_longestStallMs = std::max(m_longestStallMs, double(now - m_lastTick - 10));
        if (m_lastTick > 0 && now - m_lastTick > 60 && m_logStalls)  // LS_PROFILE=1
            std::fprintf(stderr, "GUI stall %lld ms\n",
                         static_cast<long long>(now - m_lastTick - 10));
        m_lastTick = now;
    });
    m_stallTimer->start();
    QTimer::singleShot(0, this, &MainWindow::checkRecovery);
}

MainWindow::~MainWindow() {
    m_doc->cancel();
    m_doc->waitForWorker();
}

void MainWindow::resetStallMeter() {
    m_longestStallMs = 0;
    m_lastTick = 0;
}

void MainWindow::buildWidgets() {
    m_axis = new widgets::TimeAxis(this);
    m_axis->setWindowFrames(kWindowFrames);
    m_video = new widgets::VideoView(this);
    m_video->setPlaceholderText(tr("Speaker video\n(open a clip)"));
    m_mesh = new widgets::MeshView(this);
    m_mesh->setMinimumSize(320, 240);
    m_mesh->setMesh(m_face->triangles(), m_face->vertexColors(), m_face->neutral());
    m_transport = new widgets::TransportBar(this);
    m_timeline = new widgets::TimelinePanel(m_axis, this);
    m_plots = new widgets::SynchronyPlots(m_axis, this);
    m_plots->setMinimumHeight(180);

    auto* views = new QSplitter(Qt::Horizontal, this);
    views->addWidget(m_video);
    views->addWidget(m_mesh);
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
    main->addWidget(m_plots);
    main->setStretchFactor(0, 4);
    main->setStretchFactor(1, 0);
    main->setStretchFactor(2, 3);
    main->setSizes({360, 170, 330});
    setCentralWidget(main);

    m_takes = new TakesPanel(this);
    auto* dock = new QDockWidget(tr("Takes"), this);
    dock->setObjectName(QStringLiteral("takesDock"));
    dock->setWidget(m_takes);
    addDockWidget(Qt::RightDockWidgetArea, dock);

    m_codebook = new widgets::CodebookDock(this);
    m_codebook->setCaption(tr("The codebook of the open model appears here."));
    auto* codebookDock = new QDockWidget(tr("Codebook"), this);
    codebookDock->setObjectName(QStringLiteral("codebookDock"));
    codebookDock->setWidget(m_codebook);
    addDockWidget(Qt::RightDockWidgetArea, codebookDock);
    tabifyDockWidget(dock, codebookDock);
    dock->raise();
    resizeDocks({dock}, {400}, Qt::Horizontal);
    m_atlasBuilder = new CodebookAtlasBuilder(this);
    m_usageTimer = new QTimer(this);
    m_usageTimer->setSingleShot(true);
    m_usageTimer->setInterval(250);
    m_codePreviewTimer = new QTimer(this);
    m_codePreviewTimer->setInterval(int(1000 / kDefaultFps));

    m_progressBar = new QProgressBar(this);
    m_progressBar->setMaximumWidth(220);
    m_progressBar->setVisible(false);
    m_cancel = new QToolButton(this);
    m_cancel->setText(tr("Cancel"));
    m_cancel->setVisible(false);
    m_statusModel = new QLabel(this);
    m_statusFps = new QLabel(this);
    m_statusSaved = new QLabel(this);
    statusBar()->addPermanentWidget(m_progressBar);
    statusBar()->addPermanentWidget(m_cancel);
    statusBar()->addPermanentWidget(m_statusModel);
    statusBar()->addPermanentWidget(m_statusFps);
    statusBar()->addPermanentWidget(m_statusSaved);
    m_statusModel->setText(tr("model: %1").arg(QFileInfo(m_modelPath).fileName()));
}

void MainWindow::buildActions() {
    auto sessionAction = [this](const QString& text, const QKeySequence& key, auto slot) {
        auto* a = new QAction(text, this);
        a->setShortcut(key);
        a->setShortcutContext(Qt::WindowShortcut);
        connect(a, &QAction::triggered, this, slot);
        addAction(a);
        m_sessionActions.push_back(a);
        return a;
    };
    m_resampleAction = sessionAction(tr("&Resample Selection"), QKeySequence(Qt::Key_R),
                                     &MainWindow::resampleSelection);
    m_pinAction = sessionAction(tr("&Pin / Unpin Selection"), QKeySequence(Qt::Key_P),
                                &MainWindow::togglePinSelection);
    m_takesAction = sessionAction(tr("&Takes for Window"), QKeySequence(Qt::Key_T), [this]() {
        const QList<int> sel = selection();
        if (!sel.isEmpty())
            openTakes(sel.front());
    });
    m_resampleAllAction =
        sessionAction(tr("Resample &All Unpinned"), QKeySequence(Qt::CTRL | Qt::Key_R),
                      [this]() { m_doc->resampleAllUnpinned(); });
    m_setTokenAction =
        sessionAction(tr("Set &Token..."), QKeySequence(Qt::Key_K), &MainWindow::setTokenByHand);
    for (int i = 0; i < 9; ++i) {
        auto* pick = new QAction(this);
        pick->setShortcut(QKeySequence(Qt::Key_1 + i));
        connect(pick, &QAction::triggered, this, [this, i]() {
            if (m_takes->window() >= 0 && i < int(m_takes->takes().size()))
                chooseTake(m_takes->window(), i);
        });
        addAction(pick);
    }
    auto add = [this](const QKeySequence& key, auto slot) {
        auto* a = new QAction(this);
        a->setShortcut(key);
        connect(a, &QAction::triggered, this, slot);
        addAction(a);
        return a;
    };
    add(QKeySequence(Qt::Key_Space), [this]() { m_playback->togglePlay(); });
    add(QKeySequence(Qt::Key_Left), [this]() { stepFrames(-1); });
    add(QKeySequence(Qt::Key_Right), [this]() { stepFrames(1); });
    add(QKeySequence(Qt::SHIFT | Qt::Key_Left), [this]() { stepWindows(-1); });
    add(QKeySequence(Qt::SHIFT | Qt::Key_Right), [this]() { stepWindows(1); });
    add(QKeySequence(Qt::Key_Home), [this]() { m_playback->seek(0); });
    add(QKeySequence(Qt::Key_End), [this]() { m_playback->seek(m_playback->frameCount() - 1); });
    add(QKeySequence(Qt::Key_F), [this]() { m_mesh->frameHead(); });
    add(QKeySequence(Qt::Key_L), [this]() {
        setLooping(!m_playback->isLooping());
        m_transport->setLoopEnabled(m_playback->isLooping());
    });
}

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(tr("&Open Clip..."), QKeySequence::Open, this, &MainWindow::showOpenDialog);
    file->addAction(tr("Open &Project..."), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_O), this,
                    &MainWindow::openProjectDialog);
    m_recentMenu = file->addMenu(tr("Open &Recent"));
    rebuildRecentMenu();
    file->addSeparator();
    m_saveAction = file->addAction(tr("&Save Project"), QKeySequence::Save, this,
                                   [this]() { saveProject(false); });
    m_saveAsAction = file->addAction(tr("Save Project &As..."), QKeySequence::SaveAs, this,
                                     [this]() { saveProject(true); });
    m_sessionActions << m_saveAction << m_saveAsAction;
    file->addSeparator();
    m_sessionActions << file->addAction(tr("&Export FLAME JSON..."),
                                        QKeySequence(Qt::CTRL | Qt::Key_E), this,
                                        &MainWindow::exportFlame);
    m_sessionActions << file->addAction(tr("Export L2L &npy..."), this, &MainWindow::exportNpy);
    m_sessionActions << file->addAction(tr("Export &MP4 Video..."),
                                        QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_E), this,
                                        &MainWindow::exportVideo);
    file->addSeparator();
    file->addAction(tr("Choose &Model..."), this, &MainWindow::chooseModel);
    file->addAction(tr("Choose &Face..."), this, &MainWindow::chooseFace);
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
    edit->addAction(m_resampleAction);
    edit->addAction(m_pinAction);
    edit->addAction(m_takesAction);
    edit->addAction(m_setTokenAction);
    edit->addAction(m_resampleAllAction);

    QMenu* generate = menuBar()->addMenu(tr("&Generate"));
    m_sessionActions << generate->addAction(tr("New &Seed..."), this, [this]() {
        if (!m_doc->hasSession())
            return;
        bool ok = false;
        const int seed = QInputDialog::getInt(
            this, tr("New seed"), tr("Generate the whole clip again from seed:"),
            int(m_doc->session()->seed() + 1), 0, 1 << 30, 1, &ok);
        if (ok && confirmDiscard())
            m_doc->regenerate(uint64_t(seed), [this](const Status& s) {
                if (!s.ok())
                    showError(tr("Cannot generate"), QString::fromStdString(s.error().message));
            });
    });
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
    connect(ghost, &QAction::toggled, this, [this](bool on) {
        m_mesh->setGhostVisible(on);
        updateMeshAt(m_playback->frame());
    });
    view->addAction(tr("&Frame the Head"), QKeySequence(Qt::Key_F), m_mesh,
                    &widgets::MeshView::frameHead);
    view->addAction(tr("&Reset 3D View"), m_mesh, &widgets::MeshView::resetView);
    view->addAction(tr("Show &Whole Clip"), m_axis, &widgets::TimeAxis::showAll);
    view->addSeparator();
    for (QDockWidget* d : findChildren<QDockWidget*>())
        view->addAction(d->toggleViewAction());

    QMenu* help = menuBar()->addMenu(tr("&Help"));
    help->addAction(tr("&Keyboard Shortcuts"), this, &MainWindow::showKeyboardSheet);
    help->addAction(tr("&About Listener Studio"), this, &MainWindow::showAbout);
}

void MainWindow::connectWidgets() {
    connect(m_doc, &StudioDocument::sessionReplaced, this, &MainWindow::onSessionReplaced);
    connect(m_doc, &StudioDocument::faceChanged, this, &MainWindow::onFaceChanged);
    connect(m_doc, &StudioDocument::tokensChanged, this, &MainWindow::onTokensChanged);
    connect(m_doc, &StudioDocument::cuesFound, this, [this]() {
        m_cues = m_doc->views()->cues;
        m_timeline->waveform()->setCueMarkers(cueMarkers(m_cues, kDefaultFps));
        refreshMotion();
    });
    connect(m_doc, &StudioDocument::generationPendingChanged, this, [this](bool pending) {
        updateActions();
        if (m_atlasDeferred && m_doc->hasSession()) {
            m_atlasDeferred = false;
            rebuildAtlas();
        }
        if (pending && m_doc->hasSession())
            statusBar()->showMessage(
                tr("Windows %1-%2 are not generated yet (shown at rest): Generate > Generate the "
                   "Rest")
                    .arg(m_doc->session()->readyWindows())
                    .arg(m_doc->session()->windowCount() - 1),
                15000);
    });
    connect(m_doc, &StudioDocument::modifiedChanged, this, [this]() { updateTitle(); });
    connect(m_doc, &StudioDocument::busyChanged, this, [this](bool busy) {
        m_progressBar->setVisible(busy);
        m_cancel->setVisible(busy);
        if (!busy)
            statusBar()->clearMessage();
        updateActions();
    });
    connect(m_doc, &StudioDocument::progressChanged, this,
            [this](int percent, const QString& stage) {
                m_progressBar->setValue(percent);
                statusBar()->showMessage(stage);
            });
    connect(m_cancel, &QToolButton::clicked, m_doc, &StudioDocument::cancel);

    connect(m_playback, &Playback::frameChanged, this, &MainWindow::onFrame);
    connect(m_playback, &Playback::positionChanged, this, [this](double position) {
        if (m_previewWindow < 0 && m_codePreviewCode < 0)
            updateMeshAt(position);
    });
    connect(m_playback, &Playback::playingChanged, this, [this](bool playing) {
        if (playing)
            return;
        m_axis->setPlayheadFrame(m_playback->frame());
        if (m_previewWindow < 0 && m_codePreviewCode < 0)
            updateMeshAt(m_playback->frame());  // stop on the frame shown everywhere else
    });
    connect(m_playback, &Playback::playingChanged, m_transport, &widgets::TransportBar::setPlaying);
    connect(m_transport, &widgets::TransportBar::playPauseRequested, m_playback,
            &Playback::togglePlay);
    connect(m_transport, &widgets::TransportBar::stepFramesRequested, this,
            &MainWindow::stepFrames);
    connect(m_transport, &widgets::TransportBar::stepWindowsRequested, this,
            &MainWindow::stepWindows);
    connect(m_transport, &widgets::TransportBar::jumpToStartRequested, this,
            [this]() { m_playback->seek(0); });
    connect(m_transport, &widgets::TransportBar::jumpToEndRequested, this,
            [this]() { m_playback->seek(m_playback->frameCount() - 1); });
    connect(m_transport, &widgets::TransportBar::loopToggled, this, &MainWindow::setLooping);
    auto applySampling = [this]() {
        if (!m_doc->hasSession())
            return;
        QList<int> sel = selection();
        const int begin = sel.isEmpty() ? 0 : *std::min_element(sel.begin(), sel.end());
        const int end = sel.isEmpty() ? m_doc->session()->windowCount()
                                      : *std::max_element(sel.begin(), sel.end()) + 1;
        // The transport sets temperature, top-p and (for a model with a null speaker) guidance;
        // otherwise guidance stays as the range has it.
        SamplingParams p = m_doc->session()->sampling(begin);
        p.temperature = m_transport->temperature();
        p.topP = m_transport->topP();
        if (m_transport->guidanceAvailable())
            p.guidance = m_transport->guidance();
        m_doc->setSampling(begin, end, p);
    };
    connect(m_transport, &widgets::TransportBar::temperatureChanged, this, applySampling);
    connect(m_transport, &widgets::TransportBar::topPChanged, this, applySampling);
    connect(m_transport, &widgets::TransportBar::guidanceChanged, this, applySampling);

    connect(m_timeline, &widgets::TimelinePanel::seekRequested, m_playback, &Playback::seek);
    connect(m_plots, &widgets::SynchronyPlots::seekRequested, m_playback, &Playback::seek);
    widgets::TokenTimeline* tokens = m_timeline->tokens();
    connect(tokens, &widgets::TokenTimeline::resampleRequested, this,
            [this](const QList<int>& w) { m_doc->resample(std::vector<int>(w.begin(), w.end())); });
    connect(tokens, &widgets::TokenTimeline::resampleAllRequested, this,
            [this]() { m_doc->resampleAllUnpinned(); });
    connect(tokens, &widgets::TokenTimeline::pinToggled, this,
            [this](const QList<int>& w, bool pin) {
                m_doc->setPinned(std::vector<int>(w.begin(), w.end()), pin);
            });
    connect(tokens, &widgets::TokenTimeline::takesRequested, this, &MainWindow::openTakes);
    connect(tokens, &widgets::TokenTimeline::setTokenRequested, this, [this](int window, int code) {
        if (code >= 0)
            m_doc->setToken(window, code);
        else {
            selectWindows({window});
            setTokenByHand();
        }
    });
    connect(m_takes, &TakesPanel::previewRequested, this, &MainWindow::previewTake);
    connect(m_takes, &TakesPanel::takeChosen, this, &MainWindow::chooseTake);
    connect(m_takes, &TakesPanel::moreRequested, this, [this](int window) {
        static int round = 0;
        if (m_doc->hasSession())
            m_takes->setTakes(window, m_doc->session()->takes(window, kTakeCount, ++round));
    });
    connect(m_doc->undoStack(), &QUndoStack::indexChanged, this, [this]() { updateTitle(); });

    connect(m_codebook, &widgets::CodebookDock::codePreviewRequested, this,
            &MainWindow::previewCode);
    connect(m_atlasBuilder, &CodebookAtlasBuilder::ready, this, &MainWindow::onAtlasReady);
    connect(m_atlasBuilder, &CodebookAtlasBuilder::failed, this, [this](const QString& message) {
        m_codebook->setCaption(tr("Codebook unavailable: %1").arg(message));
    });
    connect(m_atlasBuilder, &CodebookAtlasBuilder::progressChanged, this, [this](int percent) {
        m_codebook->setCaption(tr("Building the codebook atlas of %1... %2%")
                                   .arg(QFileInfo(m_atlasModel).fileName())
                                   .arg(percent));
    });
    connect(m_usageTimer, &QTimer::timeout, this, &MainWindow::updateCodebookUsage);
    connect(m_codePreviewTimer, &QTimer::timeout, this, [this]() {
        if (!m_atlas || m_codePreviewCode < 0 ||
            m_codePreviewCode >= int(m_atlas->snippets.size())) {
            stopCodePreview();
            return;
        }
        const MotionSequence& snippet = m_atlas->snippets[size_t(m_codePreviewCode)];
        if (snippet.empty())
            return;
        const int f = m_codePreviewFrame++ % snippet.frames();
        m_face->pose(snippet.data().row(f).data(), m_posed);
        m_mesh->setVertices(m_posed);
        m_mesh->setOverlayText(tr("code %1 preview  %2  frame %3/%4")
                                   .arg(m_codePreviewCode)
                                   .arg(m_codebook->selectedCode() == m_codePreviewCode &&
                                                size_t(m_codePreviewCode) < m_atlas->entries.size()
                                            ? m_atlas->entries[size_t(m_codePreviewCode)].label
                                            : QString())
                                   .arg(f + 1)
                                   .arg(snippet.frames()));
    });
}

void MainWindow::previewCode(int code) {
    m_timeline->tokens()->setHighlightedCode(code);
    if (m_codebook->selectedCode() != code)
        m_codebook->setSelectedCode(code);
    if (m_doc->hasSession()) {
        int count = 0;
        for (const TokenEntry& e : m_doc->session()->tokens())
            count += e.code == code;
        m_codebook->setOccurrences(count);
    }
    if (!m_atlas || code < 0 || code >= int(m_atlas->snippets.size()))
        return;
    m_playback->pause();
    m_codePreviewCode = code;
    m_codePreviewFrame = 0;
    m_codePreviewTimer->start();
}

void MainWindow::stopCodePreview() {
    if (m_codePreviewCode < 0)
        return;
    m_codePreviewTimer->stop();
    m_codePreviewCode = -1;
    updateMeshAt(m_playback->frame());
}

void MainWindow::onAtlasReady(std::shared_ptr<const CodebookAtlasData> atlas) {
    m_atlas = std::move(atlas);
    m_codebook->setSummaryColumns(m_atlas->columns);
    updateCodebookUsage();
    if (!m_atlas->thumbnails && !m_atlas->note.isEmpty())
        statusBar()->showMessage(tr("Codebook thumbnails unavailable: %1").arg(m_atlas->note),
                                 8000);
}

void MainWindow::updateCodebookUsage() {
    if (!m_atlas)
        return;
    std::vector<widgets::CodebookEntry> entries = m_atlas->entries;  // images are shared
    const int codes = int(entries.size());
    std::vector<int> clip(size_t(codes), 0), truth(size_t(codes), 0);
    int windows = 0;
    if (m_doc->hasSession() && m_doc->session()->bundle().config().vq.codebookSize == codes) {
        for (const TokenEntry& e : m_doc->session()->tokens())
            if (e.code >= 0 && e.code < codes) {
                ++clip[size_t(e.code)];
                ++windows;
            }
    }
    for (int c : m_atlas->groundTruthTokens)
        if (c >= 0 && c < codes)
            ++truth[size_t(c)];
    const int truthWindows = int(m_atlas->groundTruthTokens.size());
    for (int c = 0; c < codes; ++c) {
        entries[size_t(c)].predictedShare = windows ? double(clip[size_t(c)]) / windows : 0.0;
        entries[size_t(c)].encodedShare =
            truthWindows ? double(truth[size_t(c)]) / truthWindows : 0.0;
    }
    const int selected = m_codebook->selectedCode();
    m_codebook->setEntries(std::move(entries));
    m_codebook->setCaption(
        tr("%1 \u00b7 %2 codes \u00b7 usage in this clip (%3 windows%4); unused codes dimmed")
            .arg(m_atlas->modelId)
            .arg(codes)
            .arg(windows)
            .arg(truthWindows ? tr(", encoded: its ground truth") : QString()));
    if (selected >= 0 && selected < codes) {
        m_codebook->setSelectedCode(selected);
        m_codebook->setOccurrences(clip[size_t(selected)]);
    }
}

void MainWindow::showError(const QString& title, const QString& message, bool quiet) {
    m_lastError = message;
    statusBar()->showMessage(message, 10000);
    if (!quiet)
        QMessageBox::warning(this, title, message);
}

ClipSources MainWindow::siblingSources(const QString& mediaPath) {
    const QFileInfo info(mediaPath);
    const QString dir = info.absolutePath();
    const QString stem = info.completeBaseName();
    ClipSources s;
    auto media = probeMedia(mediaPath.toStdString());
    if (media.ok() && media->hasVideo)
        s.video = info.absoluteFilePath().toStdString();
    else
        s.audio = info.absoluteFilePath().toStdString();
    // A sibling wav holds the same audio as a video without its own track.
    if (media.ok() && media->hasVideo && !media->hasAudio) {
        const QString wav = firstExisting(dir, {stem + ".wav", "speech.wav", "speaker.wav"});
        if (!wav.isEmpty())
            s.audio = wav.toStdString();
    }
    s.speakerMotion = firstExisting(dir, {stem + ".speaker.json", stem + "_speaker.json",
                                          "speaker.json", "speaker_motion.npy"})
                          .toStdString();
    s.groundTruth = firstExisting(dir, {stem + ".listener.json", stem + "_listener.json",
                                        "listener.json", "listener_motion.npy"})
                        .toStdString();
    return s;
}

bool MainWindow::openClip(const QString& path, bool quiet) {
    if (path.endsWith(QLatin1String(kProjectExtension))) {
        if (!confirmDiscard())
            return false;
        m_doc->openProject(path, [this, path, quiet](const Status& s) {
            if (!s.ok()) {
                showError(tr("Cannot open project"), QString::fromStdString(s.error().message),
                          quiet);
            } else {
                addRecent(path);
                reportFaceProblem(quiet);
            }
        });
        return true;
    }
    auto info = probeMedia(path.toStdString());
    if (!info.ok()) {
        showError(tr("Cannot open clip"), QString::fromStdString(info.error().message), quiet);
        return false;
    }
    ClipSources sources = siblingSources(path);
    if (!info->hasAudio && sources.audio.empty()) {
        showError(tr("Cannot open clip"),
                  tr("%1: no audio stream. The studio needs the speaker's audio: pick a file "
                     "with an audio track, or put the audio beside it as %2.wav.")
                      .arg(path, QFileInfo(path).completeBaseName()),
                  quiet);
        return false;
    }
    const bool ok = openSources(sources, quiet);
    if (ok)
        addRecent(path);
    return ok;
}

bool MainWindow::openSources(const ClipSources& sources, bool quiet) {
    if (m_doc->isBusy()) {
        showError(tr("Cannot open clip"),
                  tr("The studio is still busy (%1); wait for it or press Cancel, then open the "
                     "clip again.")
                      .arg(statusBar()->currentMessage()),
                  quiet);
        return false;
    }
    if (!confirmDiscard())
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

QString MainWindow::trackCachePath(const QString& video) {
    QString dir = QString::fromLocal8Bit(qgetenv("LS_TRACK_CACHE_DIR"));
    if (dir.isEmpty())
        dir = QStandardPaths::writableLocation(QStandardPaths::AppLocalDataLocation) + "/tracks";
    const QFileInfo info(video);
    const QByteArray key = (info.absoluteFilePath() + "|" + QString::number(info.size()) + "|" +
                            QString::number(info.lastModified().toMSecsSinceEpoch()))
                               .toUtf8();
    const QString hash = QString::fromLatin1(
        QCryptographicHash::hash(key, QCryptographicHash::Sha1).toHex().left(12));
    return dir + "/" + info.completeBaseName() + "-" + hash + ".speaker.json";
}

void MainWindow::trackThenOpen(const ClipSources& sources, bool quiet) {
    const std::string video = sources.video;
    const QString out = trackCachePath(QString::fromStdString(video));
    QDir().mkpath(QFileInfo(out).absolutePath());
    std::shared_ptr<const FaceModel> face = m_face;
    auto summary = std::make_shared<QString>();
    m_doc->runJob(
        tr("Tracking the speaker's face"),
        [video, out, face, summary](Progress& progress) -> Status {
            LS_ASSIGN_OR_RETURN(auto tracker, SpeakerTracker::create(*face, TrackerSettings{}));
            LS_ASSIGN_OR_RETURN(SpeakerTrack track, tracker->trackVideo(video, progress));
            if (track.coverage < kMinTrackCoverage)
                return makeError(ErrorCode::NotFound,
                                 video + ": the face tracker found the speaker's face in only " +
                                     std::to_string(int(std::lround(100 * track.coverage))) +
                                     "% of the frames");
            FlameSequence seq;
            seq.motion = track.motion;
            Json provenance;
            provenance["generator"] = "listener-studio (core/track)";
            provenance["tracking"] = track.summary();
            seq.provenanceJson = provenance.dump();
            LS_TRY(writeFlameJson(out.toStdString(), seq));
            *summary = QObject::tr("tracked the speaker: %1% of %2 frames, %3 frames/s")
                           .arg(int(std::lround(100 * track.coverage)))
                           .arg(track.frames.size())
                           .arg(track.framesPerSecond, 0, 'f', 1);
            return {};
        },
        [this, sources, out, summary, quiet](const Status& s) {
            ClipSources next = sources;
            QString note;
            if (s.ok()) {
                next.speakerMotion = out.toStdString();
                note = *summary;
            } else if (s.error().code == ErrorCode::Cancelled) {
                statusBar()->showMessage(tr("Tracking cancelled; the clip was not opened"), 8000);
                return;
            } else {
                note = tr("no speaker motion (%1)").arg(QString::fromStdString(s.error().message));
            }
            openWithModel(next, quiet, note);
        });
}

bool MainWindow::openWithModel(const ClipSources& sources, bool quiet, const QString& note) {
    auto choice = chooseModelForClip(!sources.speakerMotion.empty(), m_modelPath.toStdString(),
                                     m_audioModelPath.toStdString());
    if (!choice.ok()) {
        showError(tr("Cannot open clip"), QString::fromStdString(choice.error().message), quiet);
        return false;
    }
    const QString model = QString::fromStdString(choice->path);
    if (choice->fellBack)
        m_openNote = tr("No speaker motion track%1: using the audio-only model %2")
                         .arg(note.isEmpty() ? QString() : " (" + note + ")")
                         .arg(QFileInfo(model).fileName());
    if (m_openNote.isEmpty() && !note.isEmpty())
        m_openNote = note;
    const QString usedModel = model;
    m_doc->open(sources, model, 7, [this, quiet, usedModel](const Status& s) {
        const QString openNote = std::exchange(m_openNote, QString());
        if (!s.ok()) {
            showError(tr("Cannot open clip"), QString::fromStdString(s.error().message), quiet);
            return;
        }
        m_statusModel->setText(tr("model: %1").arg(QFileInfo(usedModel).fileName()));
        if (!openNote.isEmpty())
            statusBar()->showMessage(tr("Opened %1 \u00b7 %2").arg(clipDescription(), openNote),
                                     15000);
    });
    return true;
}

QPixmap MainWindow::screenshot() {
    QPixmap shot = grab();
    if (m_mesh->isVisible()) {
        QPainter painter(&shot);
        painter.drawImage(m_mesh->mapTo(this, QPoint(0, 0)), m_mesh->grabFramebuffer());
    }
    return shot;
}

void MainWindow::waitUntilIdle() {
    m_doc->waitForWorker();
    QApplication::processEvents();
}

QString MainWindow::clipDescription() const {
    if (!m_doc->hasSession())
        return {};
    const Clip& c = m_doc->session()->clip();
    return tr("%1: %2 s, %3 windows%4%5")
        .arg(QString::fromStdString(c.name()))
        .arg(c.durationSeconds(), 0, 'f', 2)
        .arg(m_doc->session()->windowCount())
        .arg(c.speakerMotion ? tr(", speaker motion") : QString())
        .arg(c.groundTruth ? tr(", ground truth") : QString());
}

void MainWindow::setModelPath(const QString& path) {
    m_modelPath = path;
    m_statusModel->setText(tr("model: %1").arg(QFileInfo(path).fileName()));
}

void MainWindow::onSessionReplaced() {
    // A project brings its own face.
    showFace(m_doc->face());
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
    // The worker that opened the session derived the waveform and the synchrony series (unless
    // the face changed since: then they are measured here).
    const std::shared_ptr<const SessionViews> views = m_doc->views();
    const bool fresh = views && views->face == m_face.get() &&
                       int(views->listenerLip.size()) == s->motion().frames();
    if (fresh && views->waveform)
        m_timeline->waveform()->setWaveform(views->waveform);
    else
        m_timeline->waveform()->setAudio(clip.audio);
    m_timeline->tokens()->setCodebookSize(s->bundle().config().vq.codebookSize);
    m_takes->clear();

    m_videoReader.reset();
    m_video->clear();
    if (!clip.sources.video.empty()) {
        auto reader = VideoReader::open(clip.sources.video);
        if (reader.ok())
            m_videoReader.emplace(std::move(*reader));
        else
            statusBar()->showMessage(QString::fromStdString(reader.error().message), 8000);
    }
    if (!m_videoReader)
        m_video->setPlaceholderText(tr("No speaker video\n(audio-only clip)"));

    const SessionViews measured = fresh ? SessionViews{} : computeSessionViews(*s, *m_face);
    const SessionViews& v = fresh ? *views : measured;
    m_speakerLip = v.speakerLip;
    m_speakerNod = v.speakerNod;
    m_truthLip = v.truthLip;
    m_truthNod = v.truthNod;
    m_cues = v.cues;
    m_timeline->waveform()->setCueMarkers(cueMarkers(m_cues, kDefaultFps));
    m_plots->setGroundTruth(m_truthLip, m_truthNod);
    stopCodePreview();
    // A long clip's rest generates first: the atlas would compete with it for the CPU and add
    // its memory to the clip's peak.
    m_atlasDeferred = m_doc->generationPending();
    if (!m_atlasDeferred)
        rebuildAtlas();
    // refreshMotion re-poses only frames that differ from m_lastMotion: none here.
    m_listenerLip = v.listenerLip;
    m_lastMotion = s->motion().data();
    refreshTokenRow({}, true);
    refreshMotion();
    onFrame(0);
    m_mesh->frameHead();
    updateActions();
    updateTitle();
    statusBar()->showMessage(tr("Opened %1").arg(clipDescription()), 5000);
}

void MainWindow::rebuildAtlas() {
    const Session* s = m_doc->session();
    const Clip& clip = s->clip();
    // The atlas follows the model and face (built once, off the GUI thread); a new clip only
    // re-encodes its ground truth for the dock's encoded usage.
    m_atlasModel = QString::fromStdString(s->modelPath());
    if (m_atlas && (m_atlas->modelPath != m_atlasModel || m_atlas->face != m_face.get())) {
        m_atlas.reset();
        m_codebook->setEntries({});
    }
    m_atlasBuilder->build(
        m_atlasModel, m_face,
        clip.groundTruth ? std::make_shared<const MotionSequence>(*clip.groundTruth) : nullptr,
        m_atlas);
    updateCodebookUsage();
}

void MainWindow::refreshForFace() {
    const Session* s = m_doc->session();
    const Clip& clip = s->clip();
    // Lip curvature is measured on the face's landmarks; the nod series does not depend on it.
    m_speakerLip = clip.speakerMotion ? lipCurvatureOrFlat(*m_face, *clip.speakerMotion)
                                      : std::vector<double>{};
    m_truthLip =
        clip.groundTruth ? lipCurvatureOrFlat(*m_face, *clip.groundTruth) : std::vector<double>{};
    m_plots->setGroundTruth(m_truthLip, m_truthNod);
    stopCodePreview();
    rebuildAtlas();
    m_listenerLip.clear();
    refreshMotion();
    onFrame(m_playback->frame());
    m_mesh->frameHead();
}

void MainWindow::onTokensChanged(const std::vector<int>& windows) {
    // Pins and probabilities may change anywhere; alternatives only where codes changed and
    // in the few windows after them that see them as context.
    std::vector<int> touched;
    const int past = m_doc->session()->bundle().config().predictor.pastTokens;
    for (int k : windows)
        for (int j = k; j <= k + past; ++j)
            touched.push_back(j);
    refreshTokenRow(touched, false);
    refreshMotion();
    m_usageTimer->start();
    if (m_takes->window() >= 0)
        m_takes->setTakes(m_takes->window(),
                          m_doc->session()->takes(m_takes->window(), kTakeCount));
}

void MainWindow::refreshTokenRow(const std::vector<int>& windows, bool all) {
    Session* s = m_doc->session();
    if (!s)
        return;
    widgets::TokenTimeline* row = m_timeline->tokens();
    row->setTokens(s->tokens());
    widgets::WindowAlternatives& alternatives = m_alternatives;
    if (all) {
        alternatives.assign(size_t(s->windowCount()), {});
        for (int k = 0; k < s->windowCount(); ++k)
            alternatives[size_t(k)] = topAlternatives(s->distribution(k), kTopAlternatives);
        row->setAlternatives(alternatives);
    } else {
        for (int k : windows) {
            if (k < 0 || k >= s->windowCount())
                continue;
            alternatives[size_t(k)] = topAlternatives(s->distribution(k), kTopAlternatives);
            row->setWindowAlternatives(k, alternatives[size_t(k)]);
        }
    }
    std::vector<int> chosen;
    for (const TokenEntry& e : s->tokens())
        chosen.push_back(e.code);
    m_timeline->heatmap()->setData(alternatives, chosen);
}

void MainWindow::refreshMotion() {
    Session* s = m_doc->session();
    if (!s)
        return;
    const MotionSequence& motion = s->motion();
    const int frames = motion.frames();
    // Re-pose only the frames whose motion changed since the last refresh.
    if (int(m_listenerLip.size()) != frames || m_lastMotion.rows() != frames) {
        m_listenerLip = lipCurvatureOrFlat(*m_face, motion);
    } else {
        Eigen::Matrix<float, 1, kMotionDims> row;
        for (int t = 0; t < frames; ++t) {
            if (motion.data().row(t) == m_lastMotion.row(t))
                continue;
            row = motion.data().row(t);
            row.segment<3>(kRotationOffset).setZero();
            m_listenerLip[size_t(t)] = lipCurvature(m_face->poseLandmarks(row.data()));
        }
    }
    m_lastMotion = motion.data();
    const std::vector<double> listenerNod = nodSeries(motion);
    m_plots->setLipCurvature(m_speakerLip, m_listenerLip);
    m_plots->setNod(m_speakerNod, listenerNod);
    const CueAnswers answers = cueAnswers(m_cues, motion);
    m_plots->setCueResponses(widgets::SynchronyPlots::Nod, answers.pauses, answers.pauseCounter);
    m_plots->setCueResponses(widgets::SynchronyPlots::LipCurvature, answers.laughs,
                             answers.laughCounter);
    if (!m_speakerLip.empty()) {
        m_plots->setRollingPcc(widgets::rollingPearson(m_speakerLip, m_listenerLip, kRollingWindow),
                               kRollingWindow, tr("lip curvature"));
        m_plots->setTlcc(tlcc(m_speakerLip, m_listenerLip, kMaxLag), tr("lip curvature"));
    } else {
        m_plots->setRollingPcc({}, kRollingWindow);
        m_plots->setTlcc({});
    }
    updateMeshAt(m_playback->frame());
}

void MainWindow::updateMeshAt(double position) {
    Session* s = m_doc->session();
    if (!s)
        return;
    const MotionSequence& motion = s->motion();
    const int frame = int(std::floor(position));
    if (frame < 0 || frame >= motion.frames())
        return;
    const int next = std::min(frame + 1, motion.frames() - 1);
    const float w = float(position - frame);
    if (w > 0 && next != frame) {
        m_poseRow = (1.0f - w) * motion.data().row(frame) + w * motion.data().row(next);
        m_face->pose(m_poseRow.data(), m_posed);
    } else {
        m_face->pose(motion.data().row(frame).data(), m_posed);
    }
    m_mesh->setVertices(m_posed);
    const Clip& clip = s->clip();
    if (m_mesh->ghostVisible() && clip.groundTruth && frame < clip.groundTruth->frames()) {
        Vertices ghost;
        m_face->pose(clip.groundTruth->data().row(frame).data(), ghost);
        m_mesh->setGhostVertices(ghost);
    }
    const int window = std::min(frame / kWindowFrames, s->windowCount() - 1);
    const TokenEntry& e = s->tokens()[size_t(window)];
    m_mesh->setOverlayText(tr("window %1  code %2  p %3%4")
                               .arg(window)
                               .arg(e.code)
                               .arg(e.probability, 0, 'f', 2)
                               .arg(e.pinned ? tr("  pinned") : QString()));
}

void MainWindow::onFrame(int frame) {
    stopCodePreview();  // playing or seeking ends a code preview
    // While playing, the timeline's playhead (waveform, token row, heatmap, ruler, plots) moves
    // at most kPlayheadHz times a second: each move dirties strips across the whole window,
    // which Qt re-uploads for its GL composition (with the 3D view in the window), and that
    // costs more 3D frames than the smoother playhead is worth. Seeks and pauses are exact.
    const int playheadInterval = 1000 / kPlayheadHz;
    if (!m_playback->isPlaying() || !m_playheadClock.isValid() ||
        m_playheadClock.elapsed() >= playheadInterval) {
        m_playheadClock.start();
        m_axis->setPlayheadFrame(frame);
    }
    m_transport->setPosition(frame);
    // While playing, positionChanged poses the mesh at the display rate.
    if (m_previewWindow < 0 && m_codePreviewCode < 0 && !m_playback->isPlaying())
        updateMeshAt(frame);
    if (m_videoReader) {
        auto picture = m_videoReader->frameAtTime(frame / kDefaultFps);
        if (picture.ok())
            m_video->setFrame(*picture);
    }
    m_video->setFrameNumber(frame);
    m_statusFps->setText(
        m_playback->isPlaying() ? tr("%1 fps").arg(m_mesh->measuredFps(), 0, 'f', 0) : QString());
}

void MainWindow::stepFrames(int delta) {
    m_playback->pause();
    m_playback->seek(m_playback->frame() + delta);
}

void MainWindow::stepWindows(int delta) {
    m_playback->pause();
    const int window = m_playback->frame() / kWindowFrames + delta;
    m_playback->seek(std::max(0, window) * kWindowFrames);
    selectWindows({std::clamp(window, 0, std::max(0, m_axis->windowCount() - 1))});
}

void MainWindow::setLooping(bool on) {
    const QList<int> sel = selection();
    if (!on || sel.isEmpty()) {
        m_playback->setLoop(0, 0);
        m_axis->clearLoopRange();
        return;
    }
    const int begin = *std::min_element(sel.begin(), sel.end()) * kWindowFrames;
    const int end = (*std::max_element(sel.begin(), sel.end()) + 1) * kWindowFrames;
    m_playback->setLoop(begin, end);
    m_axis->setLoopRange(begin, end);
}

QList<int> MainWindow::selection() const {
    QList<int> sel = m_axis->selectedWindows();
    if (sel.isEmpty() && m_doc->hasSession())
        sel.push_back(
            std::min(m_playback->frame() / kWindowFrames, m_doc->session()->windowCount() - 1));
    return sel;
}

void MainWindow::selectWindows(const QList<int>& windows) {
    m_axis->setSelectedWindows(windows);
}

void MainWindow::resampleSelection() {
    const QList<int> sel = selection();
    Session* s = m_doc->session();
    const int k = sel.size() == 1 ? sel.front() : -1;
    const bool single = s && k >= 0 && k < s->windowCount() && !s->tokens()[size_t(k)].pinned;
    const int before = single ? s->tokens()[size_t(k)].code : -1;
    if (!m_doc->resample(std::vector<int>(sel.begin(), sel.end())) || before < 0 ||
        s->tokens()[size_t(k)].code != before)
        return;
    // A window whose code holds more probability than top-p is its own nucleus: resampling
    // cannot move it. Say so rather than leave the user pressing R.
    const std::vector<float> p = s->distribution(k);
    const double topP = s->sampling(k).topP;
    if (size_t(before) < p.size() && p[size_t(before)] >= topP)
        statusBar()->showMessage(
            tr("Window %1 keeps code %2: it holds %3% of the probability, more than top-p %4, "
               "so it is the only candidate. Raise top-p or the temperature, or open its "
               "takes (T).")
                .arg(k)
                .arg(before)
                .arg(100.0 * p[size_t(before)], 0, 'f', 0)
                .arg(topP),
            8000);
}

void MainWindow::togglePinSelection() {
    const QList<int> sel = selection();
    m_doc->togglePinned(std::vector<int>(sel.begin(), sel.end()));
}

void MainWindow::openTakes(int window) {
    if (!m_doc->hasSession() || window < 0 || window >= m_doc->session()->windowCount())
        return;
    selectWindows({window});
    m_takes->setTakes(window, m_doc->session()->takes(window, kTakeCount));
    if (auto* dock = qobject_cast<QDockWidget*>(m_takes->parentWidget())) {
        dock->show();
        dock->raise();
    }
    m_playback->seek(window * kWindowFrames);
}

void MainWindow::previewTake(int window, int index) {
    Session* s = m_doc->session();
    if (!s || m_doc->isBusy())
        return;
    if (index < 0 || index >= int(m_takes->takes().size())) {
        m_previewWindow = -1;
        updateMeshAt(m_playback->frame());
        return;
    }
    // Preview without an edit: apply, read the motion, restore the exact state.
    const TrackState before = s->state();
    s->applyTake(window, m_takes->takes()[size_t(index)]);
    const int frame =
        std::clamp(window * kWindowFrames + kWindowFrames / 2, 0, s->frameCount() - 1);
    m_face->pose(s->motion().data().row(frame).data(), m_posed);
    (void)s->restore(before);
    m_previewWindow = window;
    m_mesh->setVertices(m_posed);
    m_mesh->setOverlayText(tr("preview: window %1  take %2  code %3")
                               .arg(window)
                               .arg(index + 1)
                               .arg(m_takes->takes()[size_t(index)].code));
}

void MainWindow::chooseTake(int window, int index) {
    if (index < 0 || index >= int(m_takes->takes().size()))
        return;
    m_previewWindow = -1;
    m_doc->applyTake(window, m_takes->takes()[size_t(index)]);
}

void MainWindow::setTokenByHand() {
    if (!m_doc->hasSession())
        return;
    const QList<int> sel = selection();
    if (sel.isEmpty())
        return;
    const int window = sel.front();
    const int codes = m_doc->session()->bundle().config().vq.codebookSize;
    bool ok = false;
    const int code = QInputDialog::getInt(
        this, tr("Set token"), tr("Code for window %1 (0-%2):").arg(window).arg(codes - 1),
        std::max(0, m_doc->session()->tokens()[size_t(window)].code), 0, codes - 1, 1, &ok);
    if (ok)
        m_doc->setToken(window, code);
}

void MainWindow::updateTitle() {
    QString name = tr("Listener Studio");
    if (m_doc->hasSession()) {
        const QString project = m_doc->projectPath().isEmpty()
                                    ? QString::fromStdString(m_doc->session()->clip().name())
                                    : QFileInfo(m_doc->projectPath()).fileName();
        name = tr("%1%2 - Listener Studio").arg(project, m_doc->isModified() ? "*" : "");
        m_statusSaved->setText(m_doc->isModified() ? tr("modified") : tr("saved"));
    }
    setWindowTitle(name);
}

void MainWindow::updateActions() {
    const bool ready = m_doc->hasSession() && !m_doc->isBusy();
    for (QAction* a : m_sessionActions)
        a->setEnabled(ready);
    m_generateRestAction->setEnabled(ready && m_doc->generationPending());
}

bool MainWindow::confirmDiscard() {
    if (!m_doc->isModified())
        return true;
    const auto answer = QMessageBox::question(
        this, tr("Unsaved changes"),
        tr("The current performance has unsaved edits. Save them first?"),
        QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
    if (answer == QMessageBox::Cancel)
        return false;
    if (answer == QMessageBox::Save)
        return saveProject(false);
    return true;
}

bool MainWindow::saveProject(bool saveAs) {
    if (!m_doc->hasSession())
        return false;
    QString path = m_doc->projectPath();
    if (saveAs || path.isEmpty()) {
        const QString suggested =
            QFileInfo(QString::fromStdString(m_doc->session()->clip().sources.audio.empty()
                                                 ? m_doc->session()->clip().sources.video
                                                 : m_doc->session()->clip().sources.audio))
                .absolutePath() +
            "/" + QString::fromStdString(m_doc->session()->clip().name()) + kProjectExtension;
        path = QFileDialog::getSaveFileName(this, tr("Save project"), suggested,
                                            tr("Listener Studio project (*.lsproj)"));
        if (path.isEmpty())
            return false;
        if (!path.endsWith(QLatin1String(kProjectExtension)))
            path += QLatin1String(kProjectExtension);
    }
    const Status s = m_doc->save(path);
    if (!s.ok()) {
        showError(tr("Cannot save"), QString::fromStdString(s.error().message));
        return false;
    }
    addRecent(path);
    updateTitle();
    statusBar()->showMessage(tr("Saved %1").arg(path), 5000);
    return true;
}

void MainWindow::exportFlame() {
    if (!m_doc->hasSession())
        return;
    const QString path = QFileDialog::getSaveFileName(
        this, tr("Export FLAME JSON"),
        QString::fromStdString(m_doc->session()->clip().name()) + "_listener.json",
        tr("FLAME sequence JSON (*.json)"));
    if (path.isEmpty())
        return;
    const Status s = m_doc->exportFlameJson(path);
    if (!s.ok())
        showError(tr("Cannot export"), QString::fromStdString(s.error().message));
    else
        statusBar()->showMessage(tr("Exported %1").arg(path), 5000);
}

void MainWindow::exportNpy() {
    if (!m_doc->hasSession())
        return;
    const QString path = QFileDialog::getSaveFileName(
        this, tr("Export L2L npy"),
        QString::fromStdString(m_doc->session()->clip().name()) + "_listener.npy",
        tr("NumPy array (*.npy)"));
    if (path.isEmpty())
        return;
    const Status s = m_doc->exportNpy(path);
    if (!s.ok())
        showError(tr("Cannot export"), QString::fromStdString(s.error().message));
}

void MainWindow::exportVideo() {
    if (!m_doc->hasSession())
        return;
    QString path = QFileDialog::getSaveFileName(
        this, tr("Export MP4 video"),
        QString::fromStdString(m_doc->session()->clip().name()) + "_listener.mp4",
        tr("MP4 video (*.mp4);;Matroska (*.mkv);;QuickTime (*.mov)"));
    if (path.isEmpty())
        return;
    if (QFileInfo(path).suffix().isEmpty())
        path += QStringLiteral(".mp4");
    exportVideoTo(path);
}

bool MainWindow::exportVideoTo(const QString& path, bool quiet) {
    if (!m_doc->hasSession() || m_doc->isBusy())
        return false;
    if (const Status whole = m_doc->checkWholeClip(); !whole.ok()) {
        if (!quiet)
            showError(tr("Cannot export"), QString::fromStdString(whole.error().message));
        return false;
    }
    const Clip& clip = m_doc->session()->clip();
    PerformanceVideoSettings settings;
    settings.speakerVideo = clip.sources.video;
    settings.audioPath = clip.sources.audio.empty() ? clip.sources.video : clip.sources.audio;
    if (m_videoReader)
        settings.height = settings.width = std::clamp(m_videoReader->height(), 256, 1024);
    // The worker renders a snapshot: edits are refused while it runs, and the face is shared.
    auto motion = std::make_shared<const MotionSequence>(m_doc->session()->motion());
    std::shared_ptr<const FaceModel> face = m_face;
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
                statusBar()->showMessage(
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
                statusBar()->showMessage(tr("Video export cancelled; %1 was not written").arg(path),
                                         8000);
            else
                showError(tr("Cannot export video"), QString::fromStdString(s.error().message),
                          quiet);
        });
    return true;
}

void MainWindow::showOpenDialog() {
    QDialog dialog(this);
    dialog.setWindowTitle(tr("Open clip"));
    auto* form = new QFormLayout(&dialog);
    struct Field {
        QLineEdit* edit;
        QString filter;
    };
    std::vector<Field> fields;
    auto addField = [&](const QString& label, const QString& filter, const QString& tip) {
        auto* row = new QWidget(&dialog);
        auto* h = new QHBoxLayout(row);
        h->setContentsMargins(0, 0, 0, 0);
        auto* edit = new QLineEdit(row);
        edit->setToolTip(tip);
        edit->setMinimumWidth(380);
        auto* browse = new QPushButton(tr("Browse..."), row);
        h->addWidget(edit);
        h->addWidget(browse);
        connect(browse, &QPushButton::clicked, &dialog, [&dialog, edit, filter, label]() {
            const QString p = QFileDialog::getOpenFileName(&dialog, label, edit->text(), filter);
            if (!p.isEmpty())
                edit->setText(p);
        });
        form->addRow(label, row);
        fields.push_back({edit, filter});
        return edit;
    };
    const QString media =
        tr("Media (*.mp4 *.mkv *.webm *.mov *.avi *.wav *.mp3 *.flac *.ogg);;All files (*)");
    const QString motion = tr("Motion (*.json *.npy);;All files (*)");
    QLineEdit* mediaEdit =
        addField(tr("Video or audio"), media, tr("The speaker clip: a video with sound or audio"));
    QLineEdit* audioEdit = addField(tr("Separate audio (optional)"), media,
                                    tr("Audio for a video without a sound track"));
    QLineEdit* speakerEdit = addField(tr("Speaker motion (optional)"), motion,
                                      tr("The speaker's FLAME motion (.json or .npy)"));
    QLineEdit* truthEdit = addField(tr("Ground-truth listener (optional)"), motion,
                                    tr("A real listener track, shown as a ghost and in the plots"));
    connect(mediaEdit, &QLineEdit::editingFinished, &dialog, [=]() {
        if (!QFileInfo::exists(mediaEdit->text()))
            return;
        const ClipSources s = siblingSources(mediaEdit->text());
        if (speakerEdit->text().isEmpty())
            speakerEdit->setText(QString::fromStdString(s.speakerMotion));
        if (truthEdit->text().isEmpty())
            truthEdit->setText(QString::fromStdString(s.groundTruth));
    });
    auto* buttons =
        new QDialogButtonBox(QDialogButtonBox::Open | QDialogButtonBox::Cancel, &dialog);
    form->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    if (dialog.exec() != QDialog::Accepted || mediaEdit->text().isEmpty())
        return;
    auto info = probeMedia(mediaEdit->text().toStdString());
    if (!info.ok()) {
        showError(tr("Cannot open clip"), QString::fromStdString(info.error().message));
        return;
    }
    ClipSources s;
    (info->hasVideo ? s.video : s.audio) = mediaEdit->text().toStdString();
    if (!audioEdit->text().isEmpty())
        s.audio = audioEdit->text().toStdString();
    s.speakerMotion = speakerEdit->text().toStdString();
    s.groundTruth = truthEdit->text().toStdString();
    if (openSources(s))
        addRecent(mediaEdit->text());
}

void MainWindow::openProjectDialog() {
    const QString path = QFileDialog::getOpenFileName(this, tr("Open project"), QString(),
                                                      tr("Listener Studio project (*.lsproj)"));
    if (!path.isEmpty())
        openClip(path);
}

void MainWindow::chooseModel() {
    const QString path = QFileDialog::getOpenFileName(this, tr("Choose model"), modelsDir(),
                                                      tr("Model bundle (*.lsm)"));
    if (!path.isEmpty())
        useModel(path);
}

bool MainWindow::useModel(const QString& path, bool quiet) {
    auto bundle = ModelBundle::load(path.toStdString());
    if (!bundle.ok()) {
        showError(tr("Cannot use model"), QString::fromStdString(bundle.error().message), quiet);
        return false;
    }
    // The open clip must suit it; no fallback here: the user chose this model.
    const bool hasMotion = !m_doc->hasSession() || bool(m_doc->session()->clip().speakerMotion);
    auto choice = chooseModelForClip(hasMotion, path.toStdString());
    if (!choice.ok()) {
        showError(tr("Cannot use model"), QString::fromStdString(choice.error().message), quiet);
        return false;
    }
    if (m_doc->hasSession()) {
        const Clip& clip = m_doc->session()->clip();
        if (!quiet && !confirmDiscard())
            return false;
        setModelPath(path);
        m_doc->open(clip.sources, path, m_doc->session()->seed(), [this, quiet](const Status& s) {
            if (!s.ok())
                showError(tr("Cannot use model"), QString::fromStdString(s.error().message), quiet);
        });
    } else {
        setModelPath(path);
    }
    return true;
}

void MainWindow::chooseFace() {
    const QString path = QFileDialog::getOpenFileName(
        this, tr("Choose face"), QString(),
        tr("FLAME model converted by scripts/flame_to_npz.py (*.npz);;All files (*)"));
    if (!path.isEmpty())
        useFace(path);
}

namespace {

Result<std::shared_ptr<FaceModel>> loadFace(const QString& face) {
    if (face == QLatin1String("proxy"))
        return std::shared_ptr<FaceModel>(std::make_shared<ProxyHead>());
    LS_ASSIGN_OR_RETURN(auto flame, FlameModel::load(face.toStdString()));
    return std::shared_ptr<FaceModel>(std::move(flame));
}

}  // namespace

bool MainWindow::useFace(const QString& path, bool quiet) {
    if (path != m_faceName) {
        auto face = loadFace(path);
        if (!face.ok()) {
            showError(tr("Cannot use face"), QString::fromStdString(face.error().message), quiet);
            return false;
        }
        installFace(*face, path);
    }
    // The document records it; its faceChanged finds this face already shown.
    m_doc->setFace(m_faceName);
    return true;
}

void MainWindow::showFace(const QString& face) {
    m_faceProblem.clear();
    if (face == m_faceName)
        return;
    auto loaded = loadFace(face);
    if (loaded.ok()) {
        installFace(*loaded, face);
        return;
    }
    m_faceProblem = QString::fromStdString(loaded.error().message);
    if (m_faceName != QLatin1String("proxy"))
        installFace(std::make_shared<ProxyHead>(), QStringLiteral("proxy"));
}

void MainWindow::installFace(std::shared_ptr<FaceModel> face, const QString& name) {
    m_face = std::move(face);
    m_faceName = name;
    m_doc->setViewFace(m_face);
    m_mesh->setMesh(m_face->triangles(), m_face->vertexColors(), m_face->neutral());
}

void MainWindow::onFaceChanged(const QString& face) {
    const QString shown = m_faceName;
    showFace(face);
    if (!m_faceProblem.isEmpty())
        showError(tr("Cannot use face"), m_faceProblem, true);
    if (m_faceName != shown && m_doc->hasSession())
        refreshForFace();
}

void MainWindow::reportFaceProblem(bool quiet) {
    if (m_faceProblem.isEmpty())
        return;
    showError(tr("Face not found"),
              tr("%1\nThe performance is shown on the proxy head; the project still names its "
                 "face, so saving keeps it. Choose File > Choose Face to replace it.")
                  .arg(m_faceProblem),
              quiet);
}

void MainWindow::addRecent(const QString& path) {
    QSettings settings;
    QStringList recent = settings.value(QStringLiteral("recentFiles")).toStringList();
    recent.removeAll(path);
    recent.prepend(QFileInfo(path).absoluteFilePath());
    while (recent.size() > 8)
        recent.removeLast();
    settings.setValue(QStringLiteral("recentFiles"), recent);
    rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
    m_recentMenu->clear();
    const QStringList recent = QSettings().value(QStringLiteral("recentFiles")).toStringList();
    for (const QString& p : recent)
        m_recentMenu->addAction(QFileInfo(p).fileName(), this, [this, p]() { openClip(p); })
            ->setToolTip(p);
    m_recentMenu->setEnabled(!recent.isEmpty());
}

void MainWindow::autosave() {
    if (!m_doc->isModified() || m_doc->isBusy())
        return;
    const Status s = m_doc->writeAutosave(m_autosavePath);
    if (!s.ok())
        statusBar()->showMessage(
            tr("Autosave failed: %1").arg(QString::fromStdString(s.error().message)), 8000);
}

void MainWindow::recoverUnsavedWork(const QString& path, bool quiet) {
    m_doc->openProject(
        path,
        [this, path, quiet](const Status& s) {
            if (s.ok()) {
                QFile::remove(path);
                reportFaceProblem(quiet);
            } else {
                showError(tr("Cannot recover"), QString::fromStdString(s.error().message), quiet);
            }
        },
        true);
}

void MainWindow::checkRecovery() {
    const auto files = recoveryFiles();
    for (const std::string& f : files) {
        const QString path = QString::fromStdString(f);
        if (path == m_autosavePath)
            continue;
        if (qEnvironmentVariableIsSet("LS_NO_RECOVERY_PROMPT"))
            return;
        const auto answer = QMessageBox::question(
            this, tr("Recover unsaved work?"),
            tr("Listener Studio did not close cleanly last time. Recover the unsaved "
               "performance from %1?")
                .arg(QFileInfo(path).lastModified().toString()),
            QMessageBox::Yes | QMessageBox::Discard | QMessageBox::Ignore, QMessageBox::Yes);
        if (answer == QMessageBox::Yes) {
            recoverUnsavedWork(path);
            return;
        }
        if (answer == QMessageBox::Discard)
            QFile::remove(path);
    }
}

void MainWindow::closeEvent(QCloseEvent* event) {
    if (!confirmDiscard()) {
        event->ignore();
        return;
    }
    m_doc->cancel();
    m_atlasBuilder->cancel();
    m_doc->waitForWorker();
    QFile::remove(m_autosavePath);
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

void MainWindow::showKeyboardSheet() {
    QMessageBox::information(
        this, tr("Keyboard Shortcuts"),
        tr("<table cellpadding=3>"
           "<tr><td><b>Space</b></td><td>play / pause</td></tr>"
           "<tr><td><b>Left / Right</b></td><td>one frame</td></tr>"
           "<tr><td><b>Shift+Left / Right</b></td><td>one window</td></tr>"
           "<tr><td><b>Home / End</b></td><td>start / end</td></tr>"
           "<tr><td><b>R</b></td><td>resample the selected windows</td></tr>"
           "<tr><td><b>P</b></td><td>pin / unpin the selection</td></tr>"
           "<tr><td><b>T</b></td><td>takes for the window; <b>1-9</b> pick one</td></tr>"
           "<tr><td><b>K</b></td><td>set a token by hand</td></tr>"
           "<tr><td><b>Ctrl+R</b></td><td>resample all unpinned windows</td></tr>"
           "<tr><td><b>Ctrl+Z / Ctrl+Shift+Z</b></td><td>undo / redo</td></tr>"
           "<tr><td><b>Ctrl+S</b></td><td>save the project</td></tr>"
           "<tr><td><b>Ctrl+O</b></td><td>open a clip</td></tr>"
           "<tr><td><b>Ctrl+E</b></td><td>export FLAME JSON</td></tr>"
           "<tr><td><b>Ctrl+Shift+E</b></td><td>export an MP4 video</td></tr>"
           "<tr><td><b>F</b></td><td>frame the head in the 3D view</td></tr>"
           "<tr><td><b>G</b></td><td>ground-truth ghost on / off</td></tr>"
           "<tr><td><b>L</b></td><td>loop the selection</td></tr></table>"));
}

void MainWindow::showAbout() {
    QMessageBox::about(this, tr("About Listener Studio"),
                       tr("<p><b>Listener Studio</b> 0.1.0</p><p>Generates and curates the "
                          "nonverbal behaviour of a listener in a conversation, after Ng et al., "
                          "\"Learning to Listen: Modeling Non-Deterministic Dyadic Facial "
                          "Motion\" (CVPR 2022).</p>"));
}

}  // namespace ls::studio
