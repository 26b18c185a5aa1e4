#include "app/studio/windoweditor.h"

#include <algorithm>
#include <cmath>

#include <QDockWidget>
#include <QInputDialog>

#include "app/studio/intensitydialog.h"
#include "app/studio/listenerview.h"
#include "app/studio/playback.h"
#include "app/studio/steerdialog.h"
#include "app/studio/studiodocument.h"
#include "app/studio/studiostatusbar.h"
#include "app/studio/takespanel.h"
#include "core/model/tokenpick.h"
#include "widgets/common/timeaxis.h"
#include "widgets/timeline/probabilityheatmap.h"
#include "widgets/timeline/timelinepanel.h"
#include "widgets/timeline/tokentimeline.h"
#include "widgets/transport/transportbar.h"

namespace ls::studio {

namespace {

constexpr int kTopAlternatives = 5;
constexpr int kTakeCount = 4;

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

std::vector<int> toVector(const QList<int>& windows) {
    return std::vector<int>(windows.begin(), windows.end());
}

}  // namespace

WindowEditor::WindowEditor(StudioDocument* document, widgets::TimeAxis* axis,
                           widgets::TimelinePanel* timeline, widgets::TransportBar* transport,
                           Playback* playback, ListenerView* listener, StudioStatusBar* status,
                           QWidget* parent)
    : QObject(parent),
      m_doc(document),
      m_axis(axis),
      m_timeline(timeline),
      m_transport(transport),
      m_playback(playback),
      m_listener(listener),
      m_status(status),
      m_parent(parent) {
    m_takes = new TakesPanel(parent);
    connect(m_doc, &StudioDocument::sessionReplaced, this, [this]() {
        m_takes->clear();
        m_timeline->tokens()->setCodebookSize(m_doc->session()->bundle().config().vq.codebookSize);
        refreshTokenRow({}, true);
        refreshAdjustedRanges();
    });
    connect(m_doc, &StudioDocument::tokensChanged, this, &WindowEditor::onTokensChanged);

    connect(m_transport, &widgets::TransportBar::stepFramesRequested, this,
            &WindowEditor::stepFrames);
    connect(m_transport, &widgets::TransportBar::stepWindowsRequested, this,
            &WindowEditor::stepWindows);
    connect(m_transport, &widgets::TransportBar::loopToggled, this, &WindowEditor::setLooping);
    connect(m_transport, &widgets::TransportBar::temperatureChanged, this,
            &WindowEditor::applySampling);
    connect(m_transport, &widgets::TransportBar::topPChanged, this, &WindowEditor::applySampling);
    connect(m_transport, &widgets::TransportBar::guidanceChanged, this,
            &WindowEditor::applySampling);

    widgets::TokenTimeline* tokens = m_timeline->tokens();
    connect(tokens, &widgets::TokenTimeline::resampleRequested, this,
            [this](const QList<int>& w) { m_doc->resample(toVector(w)); });
    connect(tokens, &widgets::TokenTimeline::resampleAllRequested, m_doc,
            &StudioDocument::resampleAllUnpinned);
    connect(tokens, &widgets::TokenTimeline::pinToggled, this,
            [this](const QList<int>& w, bool pin) { m_doc->setPinned(toVector(w), pin); });
    connect(tokens, &widgets::TokenTimeline::takesRequested, this, &WindowEditor::openTakes);
    // A code set from the row's menu, or dropped on it from the Codebook dock; -1 asks.
    connect(tokens, &widgets::TokenTimeline::setTokenRequested, this, [this](int window, int code) {
        if (code >= 0) {
            m_doc->setToken(window, code);
        } else {
            selectWindows({window});
            setTokenByHand();
        }
    });
    connect(m_takes, &TakesPanel::previewRequested, this, &WindowEditor::previewTake);
    connect(m_takes, &TakesPanel::takeChosen, this, [this](int, int index) { chooseTake(index); });
    connect(m_takes, &TakesPanel::moreRequested, this, [this](int window) {
        if (m_doc->hasSession())
            m_takes->setTakes(window, m_doc->session()->takes(window, kTakeCount, ++m_moreRound));
    });
}

QList<int> WindowEditor::selection() const {
    QList<int> sel = m_axis->selectedWindows();
    if (sel.isEmpty() && m_doc->hasSession())
        sel.push_back(
            std::min(m_playback->frame() / kWindowFrames, m_doc->session()->windowCount() - 1));
    return sel;
}

std::pair<int, int> WindowEditor::selectionFrames() const {
    const QList<int> sel = selection();
    if (sel.isEmpty() || !m_doc->hasSession())
        return {0, 0};
    const int frames = m_doc->session()->frameCount();
    const int begin = *std::min_element(sel.begin(), sel.end()) * kWindowFrames;
    const int end = (*std::max_element(sel.begin(), sel.end()) + 1) * kWindowFrames;
    return {std::min(begin, frames), std::min(end, frames)};
}

void WindowEditor::adjustSelection() {
    if (!m_doc->hasSession() || m_doc->isBusy())
        return;
    const auto [begin, end] = selectionFrames();
    if (end <= begin)
        return;
    IntensityDialog dialog(m_doc, begin, end, m_parent);
    dialog.exec();
}

void WindowEditor::steerSelection() {
    if (!m_doc->hasSession() || m_doc->isBusy())
        return;
    const QList<int> sel = selection();
    if (sel.isEmpty())
        return;
    if (Status s = m_doc->session()->prepareSteering(); !s.ok()) {
        m_status->reportProblem(tr("Cannot steer"), QString::fromStdString(s.error().message));
        return;
    }
    SteerDialog dialog(m_doc, *std::min_element(sel.begin(), sel.end()),
                       *std::max_element(sel.begin(), sel.end()) + 1, m_parent);
    dialog.exec();
}

void WindowEditor::clearSelectionAdjustments() {
    if (!m_doc->hasSession())
        return;
    const auto [begin, end] = selectionFrames();
    std::vector<MotionAdjustment> kept;
    for (const MotionAdjustment& a : m_doc->session()->adjustments())
        if (a.end <= begin || a.begin >= end)
            kept.push_back(a);
    if (kept.size() == m_doc->session()->adjustments().size()) {
        m_status->showMessage(tr("No intensity or smoothing in the selection"), 3000);
        return;
    }
    m_doc->edit(tr("Clear intensity and smoothing"),
                StudioDocument::adjustmentsOperation(std::move(kept)));
}

void WindowEditor::selectWindows(const QList<int>& windows) {
    m_axis->setSelectedWindows(windows);
}

void WindowEditor::applySampling() {
    if (!m_doc->hasSession())
        return;
    const QList<int> sel = selection();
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
}

void WindowEditor::refreshAdjustedRanges() {
    std::vector<widgets::AdjustedRange> ranges;
    if (!m_doc->hasSession()) {
        m_timeline->tokens()->setAdjustedRanges({});
        return;
    }
    // Steered runs of windows (equal strengths), in the accent's complement.
    const Session& session = *m_doc->session();
    for (int k = 0; k < session.windowCount();) {
        const std::array<double, kIntents> steer = session.sampling(k).steer;
        int e = k + 1;
        while (e < session.windowCount() && session.sampling(e).steer == steer)
            ++e;
        if (session.sampling(k).steered()) {
            ranges.push_back(
                {k * kWindowFrames, e * kWindowFrames,
                 tr("steered: %1 (windows %2-%3)").arg(steeringText(steer)).arg(k).arg(e - 1),
                 QColor(0x38, 0xbd, 0xf8)});
        }
        k = e;
    }
    for (const MotionAdjustment& a : session.adjustments()) {
        QString label = tr("frames %1-%2: face %3%, head %4%")
                            .arg(a.begin)
                            .arg(a.end - 1)
                            .arg(std::lround(a.expressionGain * 100))
                            .arg(std::lround(a.rotationGain * 100));
        if (a.smoothingFrames > 0)
            label += tr(", smoothed (%1 fr)").arg(a.smoothingFrames, 0, 'f', 1);
        ranges.push_back({a.begin, a.end, label});
    }
    m_timeline->tokens()->setAdjustedRanges(std::move(ranges));
}

void WindowEditor::onTokensChanged(const std::vector<int>& windows) {
    refreshAdjustedRanges();
    // Pins and probabilities may change anywhere; alternatives only where codes changed and
    // in the few windows after them that see them as context.
    std::vector<int> touched;
    const int past = m_doc->session()->bundle().config().predictor.pastTokens;
    for (int k : windows)
        for (int j = k; j <= k + past; ++j)
            touched.push_back(j);
    refreshTokenRow(touched, false);
    if (m_takes->window() >= 0)
        m_takes->setTakes(m_takes->window(),
                          m_doc->session()->takes(m_takes->window(), kTakeCount));
}

void WindowEditor::refreshTokenRow(const std::vector<int>& windows, bool all) {
    Session* s = m_doc->session();
    if (!s)
        return;
    widgets::TokenTimeline* row = m_timeline->tokens();
    row->setTokens(s->tokens());
    if (all) {
        m_alternatives.assign(size_t(s->windowCount()), {});
        for (int k = 0; k < s->windowCount(); ++k)
            m_alternatives[size_t(k)] = topAlternatives(s->distribution(k), kTopAlternatives);
        row->setAlternatives(m_alternatives);
    } else {
        for (int k : windows) {
            if (k < 0 || k >= s->windowCount())
                continue;
            m_alternatives[size_t(k)] = topAlternatives(s->distribution(k), kTopAlternatives);
            row->setWindowAlternatives(k, m_alternatives[size_t(k)]);
        }
    }
    std::vector<int> chosen;
    for (const TokenEntry& e : s->tokens())
        chosen.push_back(e.code);
    m_timeline->heatmap()->setData(m_alternatives, chosen);
}

void WindowEditor::resampleSelection() {
    const QList<int> sel = selection();
    Session* s = m_doc->session();
    const int k = sel.size() == 1 ? sel.front() : -1;
    const bool single = s && k >= 0 && k < s->windowCount() && !s->tokens()[size_t(k)].pinned;
    const int before = single ? s->tokens()[size_t(k)].code : -1;
    if (!m_doc->resample(toVector(sel)) || before < 0 || s->tokens()[size_t(k)].code != before)
        return;
    // A window whose code holds more probability than top-p is its own nucleus: resampling
    // cannot move it. Say so rather than leave the user pressing R.
    const std::vector<float> p = s->distribution(k);
    const double topP = s->sampling(k).topP;
    if (const int faces = s->bundle().config().vq.faceCodes; faces > 0) {
        // Factored codes: head and face are drawn apart, each from its own nucleus.
        const CodeMarginals m = codeMarginals(p.data(), int(p.size()), faces, before);
        if (m.head >= topP && m.face >= topP)
            m_status->showMessage(
                tr("Window %1 keeps code %2: its head code holds %3% and its face code %4% of "
                   "their probability, more than top-p %5, so each is the only candidate. Raise "
                   "top-p or the temperature, or open its takes (T).")
                    .arg(k)
                    .arg(before)
                    .arg(100.0 * m.head, 0, 'f', 0)
                    .arg(100.0 * m.face, 0, 'f', 0)
                    .arg(topP),
                8000);
        return;
    }
    if (size_t(before) < p.size() && p[size_t(before)] >= topP)
        m_status->showMessage(
            tr("Window %1 keeps code %2: it holds %3% of the probability, more than top-p %4, "
               "so it is the only candidate. Raise top-p or the temperature, or open its "
               "takes (T).")
                .arg(k)
                .arg(before)
                .arg(100.0 * p[size_t(before)], 0, 'f', 0)
                .arg(topP),
            8000);
}

void WindowEditor::togglePinSelection() {
    m_doc->togglePinned(toVector(selection()));
}

void WindowEditor::openTakes(int window) {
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

void WindowEditor::previewTake(int window, int index) {
    if (index < 0 || index >= int(m_takes->takes().size())) {
        if (m_listener->isPreviewing())
            m_listener->endPreview();
        return;
    }
    const Take& take = m_takes->takes()[size_t(index)];
    const auto frame = m_doc->previewTake(window, take);
    if (!frame)
        return;
    m_listener->showPreview(
        frame->data(),
        tr("preview: window %1  take %2  code %3").arg(window).arg(index + 1).arg(take.code));
}

void WindowEditor::chooseTake(int index) {
    const int window = m_takes->window();
    if (window < 0 || index < 0 || index >= int(m_takes->takes().size()))
        return;
    if (m_listener->isPreviewing())
        m_listener->endPreview();
    m_doc->applyTake(window, m_takes->takes()[size_t(index)]);
}

void WindowEditor::setTokenByHand() {
    if (!m_doc->hasSession())
        return;
    const QList<int> sel = selection();
    if (sel.isEmpty())
        return;
    const int window = sel.front();
    const int codes = m_doc->session()->bundle().config().vq.codebookSize;
    bool ok = false;
    const int code = QInputDialog::getInt(
        m_parent, tr("Set token"), tr("Code for window %1 (0-%2):").arg(window).arg(codes - 1),
        std::max(0, m_doc->session()->tokens()[size_t(window)].code), 0, codes - 1, 1, &ok);
    if (ok)
        m_doc->setToken(window, code);
}

void WindowEditor::stepFrames(int delta) {
    m_playback->pause();
    m_playback->seek(m_playback->frame() + delta);
}

void WindowEditor::stepWindows(int delta) {
    m_playback->pause();
    const int window = m_playback->frame() / kWindowFrames + delta;
    m_playback->seek(std::max(0, window) * kWindowFrames);
    selectWindows({std::clamp(window, 0, std::max(0, m_axis->windowCount() - 1))});
}

void WindowEditor::setLooping(bool on) {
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

}  // namespace ls::studio
