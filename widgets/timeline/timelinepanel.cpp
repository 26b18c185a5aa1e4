#include "widgets/timeline/timelinepanel.h"

#include <QGridLayout>
#include <QLabel>
#include <QScrollBar>

#include <cmath>

#include "widgets/common/timeaxis.h"
#include "widgets/common/timeruler.h"
#include "widgets/timeline/probabilityheatmap.h"
#include "widgets/timeline/tokentimeline.h"
#include "widgets/waveform/waveformview.h"

namespace ls::widgets {
namespace {
constexpr double kScrollUnitsPerFrame = 8.0;
}

TimelinePanel::TimelinePanel(TimeAxis* axis, QWidget* parent)
    : QWidget(parent), m_axis(axis ? axis : new TimeAxis(this)) {
    auto* grid = new QGridLayout(this);
    grid->setContentsMargins(4, 2, 4, 2);
    grid->setHorizontalSpacing(6);
    grid->setVerticalSpacing(3);
    auto label = [this](const QString& text) {
        auto* l = new QLabel(text, this);
        l->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
        QPalette pal = l->palette();
        QColor c = pal.color(QPalette::WindowText);
        c.setAlpha(170);
        pal.setColor(QPalette::WindowText, c);
        l->setPalette(pal);
        return l;
    };
    m_ruler = new TimeRuler(m_axis, this);
    m_waveform = new WaveformView(m_axis, this);
    m_tokens = new TokenTimeline(m_axis, this);
    m_heatmap = new ProbabilityHeatmap(m_axis, this);
    m_scroll = new QScrollBar(Qt::Horizontal, this);
    m_heatmapLabel = label(tr("prob map"));

    grid->addWidget(m_ruler, 0, 1);
    grid->addWidget(label(tr("waveform")), 1, 0);
    grid->addWidget(m_waveform, 1, 1);
    grid->addWidget(label(tr("tokens")), 2, 0);
    grid->addWidget(m_tokens, 2, 1);
    grid->addWidget(m_heatmapLabel, 3, 0);
    grid->addWidget(m_heatmap, 3, 1);
    grid->addWidget(m_scroll, 4, 1);
    grid->setColumnStretch(1, 1);
    grid->setRowStretch(1, 3);
    grid->setRowStretch(2, 2);
    grid->setRowStretch(3, 3);

    connect(m_ruler, &TimeRuler::seekRequested, this, &TimelinePanel::seekRequested);
    connect(m_waveform, &WaveformView::seekRequested, this, &TimelinePanel::seekRequested);
    connect(m_tokens, &TokenTimeline::seekRequested, this, &TimelinePanel::seekRequested);
    connect(m_axis, &TimeAxis::visibleRangeChanged, this, &TimelinePanel::syncScrollBar);
    connect(m_axis, &TimeAxis::frameCountChanged, this, &TimelinePanel::syncScrollBar);
    connect(m_scroll, &QScrollBar::valueChanged, this, [this](int value) {
        if (!m_syncing)
            m_axis->scrollTo(value / kScrollUnitsPerFrame);
    });
    syncScrollBar();
}

void TimelinePanel::syncScrollBar() {
    m_syncing = true;
    const double total = std::max(1, m_axis->frameCount());
    m_scroll->setRange(0, int(std::lround((total - m_axis->visibleSpan()) * kScrollUnitsPerFrame)));
    m_scroll->setPageStep(int(std::lround(m_axis->visibleSpan() * kScrollUnitsPerFrame)));
    m_scroll->setSingleStep(int(std::max(1.0, m_axis->visibleSpan() * kScrollUnitsPerFrame / 20)));
    m_scroll->setValue(int(std::lround(m_axis->visibleStart() * kScrollUnitsPerFrame)));
    m_syncing = false;
}

void TimelinePanel::setHeatmapVisible(bool visible) {
    m_heatmap->setVisible(visible);
    m_heatmapLabel->setVisible(visible);
}

bool TimelinePanel::isHeatmapVisible() const {
    return !m_heatmap->isHidden();
}

}  // namespace ls::widgets
