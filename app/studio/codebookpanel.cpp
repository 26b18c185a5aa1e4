#include "app/studio/codebookpanel.h"

#include <QFileInfo>
#include <QTimer>

#include "app/studio/codebookatlas.h"
#include "app/studio/listenerview.h"
#include "app/studio/playback.h"
#include "app/studio/studiodocument.h"
#include "app/studio/studiostatusbar.h"
#include "core/session/clip.h"
#include "widgets/codebook/codebookdock.h"
#include "widgets/timeline/tokentimeline.h"

namespace ls::studio {

CodebookPanel::CodebookPanel(StudioDocument* document, ListenerView* listener,
                             widgets::TokenTimeline* tokens, Playback* playback,
                             StudioStatusBar* status, QWidget* parent)
    : QObject(parent),
      m_doc(document),
      m_listener(listener),
      m_tokens(tokens),
      m_playback(playback),
      m_status(status) {
    m_dock = new widgets::CodebookDock(parent);
    m_dock->setCaption(tr("The codebook of the open model appears here."));
    m_builder = new CodebookAtlasBuilder(this);
    m_usageTimer = new QTimer(this);
    m_usageTimer->setSingleShot(true);
    m_usageTimer->setInterval(250);
    m_previewTimer = new QTimer(this);
    m_previewTimer->setInterval(int(1000 / kDefaultFps));

    connect(m_doc, &StudioDocument::sessionReplaced, this, &CodebookPanel::onSessionReplaced);
    connect(m_doc, &StudioDocument::tokensChanged, m_usageTimer, qOverload<>(&QTimer::start));
    connect(m_doc, &StudioDocument::generationPendingChanged, this, [this]() {
        if (m_atlasDeferred && m_doc->hasSession()) {
            m_atlasDeferred = false;
            rebuildAtlas();
        }
    });
    connect(m_listener, &ListenerView::faceReplaced, this, [this]() {
        stopPreview();
        rebuildAtlas();
    });
    connect(m_playback, &Playback::frameChanged, this, &CodebookPanel::stopPreview);
    connect(m_dock, &widgets::CodebookDock::codePreviewRequested, this,
            &CodebookPanel::previewCode);
    connect(m_builder, &CodebookAtlasBuilder::ready, this, &CodebookPanel::onAtlasReady);
    connect(m_builder, &CodebookAtlasBuilder::failed, this, [this](const QString& message) {
        m_dock->setCaption(tr("Codebook unavailable: %1").arg(message));
    });
    connect(m_builder, &CodebookAtlasBuilder::progressChanged, this, [this](int percent) {
        m_dock->setCaption(tr("Building the codebook atlas of %1... %2%")
                               .arg(QFileInfo(m_atlasModel).fileName())
                               .arg(percent));
    });
    connect(m_usageTimer, &QTimer::timeout, this, &CodebookPanel::updateUsage);
    connect(m_previewTimer, &QTimer::timeout, this, &CodebookPanel::showPreviewFrame);
}

void CodebookPanel::onSessionReplaced() {
    stopPreview();
    // A long clip's rest generates first: the atlas would compete with it for the CPU and add
    // its memory to the clip's peak.
    m_atlasDeferred = m_doc->generationPending();
    if (!m_atlasDeferred)
        rebuildAtlas();
}

void CodebookPanel::rebuildAtlas() {
    const Session* s = m_doc->session();
    const Clip& clip = s->clip();
    // The atlas follows the model and face; a new clip only re-encodes its ground truth for
    // the encoded usage.
    m_atlasModel = QString::fromStdString(s->modelPath());
    const std::shared_ptr<FaceModel>& face = m_listener->face();
    if (m_atlas && (m_atlas->modelPath != m_atlasModel || m_atlas->face != face.get())) {
        m_atlas.reset();
        m_dock->setEntries({});
    }
    m_builder->build(
        m_atlasModel, face,
        clip.groundTruth ? std::make_shared<const MotionSequence>(*clip.groundTruth) : nullptr,
        m_atlas);
    updateUsage();
}

void CodebookPanel::previewCode(int code) {
    m_tokens->setHighlightedCode(code);
    if (m_dock->selectedCode() != code)
        m_dock->setSelectedCode(code);
    if (m_doc->hasSession()) {
        int count = 0;
        for (const TokenEntry& e : m_doc->session()->tokens())
            count += e.code == code;
        m_dock->setOccurrences(count);
    }
    if (!m_atlas || code < 0 || code >= int(m_atlas->snippets.size()))
        return;
    m_playback->pause();
    m_previewCode = code;
    m_previewFrame = 0;
    m_previewTimer->start();
}

void CodebookPanel::stopPreview() {
    if (m_previewCode < 0)
        return;
    m_previewTimer->stop();
    m_previewCode = -1;
    m_listener->endPreview();
}

void CodebookPanel::showPreviewFrame() {
    if (!m_atlas || m_previewCode < 0 || m_previewCode >= int(m_atlas->snippets.size())) {
        stopPreview();
        return;
    }
    const MotionSequence& snippet = m_atlas->snippets[size_t(m_previewCode)];
    if (snippet.empty())
        return;
    const int f = m_previewFrame++ % snippet.frames();
    const QString label =
        m_dock->selectedCode() == m_previewCode && size_t(m_previewCode) < m_atlas->entries.size()
            ? m_atlas->entries[size_t(m_previewCode)].label
            : QString();
    m_listener->showPreview(snippet.data().row(f).data(), tr("code %1 preview  %2  frame %3/%4")
                                                              .arg(m_previewCode)
                                                              .arg(label)
                                                              .arg(f + 1)
                                                              .arg(snippet.frames()));
}

void CodebookPanel::onAtlasReady(std::shared_ptr<const CodebookAtlasData> atlas) {
    m_atlas = std::move(atlas);
    m_dock->setSummaryColumns(m_atlas->columns);
    updateUsage();
    if (!m_atlas->thumbnails && !m_atlas->note.isEmpty())
        m_status->showMessage(tr("Codebook thumbnails unavailable: %1").arg(m_atlas->note), 8000);
}

void CodebookPanel::updateUsage() {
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
    const int selected = m_dock->selectedCode();
    m_dock->setEntries(std::move(entries));
    m_dock->setCaption(
        tr("%1 \u00b7 %2 codes \u00b7 usage in this clip (%3 windows%4); unused codes dimmed")
            .arg(m_atlas->modelId)
            .arg(codes)
            .arg(windows)
            .arg(truthWindows ? tr(", encoded: its ground truth") : QString()));
    if (selected >= 0 && selected < codes) {
        m_dock->setSelectedCode(selected);
        m_dock->setOccurrences(clip[size_t(selected)]);
    }
}

}  // namespace ls::studio
