#include "widgets/transport/transportbar.h"

#include <QDoubleSpinBox>
#include <QEvent>
#include <QHBoxLayout>
#include <QLabel>
#include <QPainter>
#include <QPainterPath>
#include <QSignalBlocker>
#include <QToolButton>

#include <algorithm>
#include <cmath>

namespace ls::widgets {
namespace {

// Media glyphs drawn in the palette's text colour (the style's stock media icons are made for
// light themes). `kind`: start, wback, fback, play, pause, ffwd, wfwd, end, loop.
QIcon glyph(const QString& kind, const QColor& colour) {
    const int s = 32;
    QPixmap pm(s, s);
    pm.fill(Qt::transparent);
    QPainter p(&pm);
    p.setRenderHint(QPainter::Antialiasing);
    p.setPen(Qt::NoPen);
    p.setBrush(colour);
    auto triangle = [&](double x, double w, bool right) {
        QPainterPath path;
        if (right) {
            path.moveTo(x, 8);
            path.lineTo(x + w, 16);
            path.lineTo(x, 24);
        } else {
            path.moveTo(x + w, 8);
            path.lineTo(x, 16);
            path.lineTo(x + w, 24);
        }
        path.closeSubpath();
        p.drawPath(path);
    };
    if (kind == QLatin1String("play")) {
        triangle(10, 14, true);
    } else if (kind == QLatin1String("pause")) {
        p.drawRect(QRectF(9, 8, 5, 16));
        p.drawRect(QRectF(18, 8, 5, 16));
    } else if (kind == QLatin1String("fback")) {
        triangle(10, 10, false);
        p.drawRect(QRectF(21, 8, 3, 16));
    } else if (kind == QLatin1String("ffwd")) {
        p.drawRect(QRectF(8, 8, 3, 16));
        triangle(12, 10, true);
    } else if (kind == QLatin1String("wback")) {
        triangle(6, 10, false);
        triangle(16, 10, false);
    } else if (kind == QLatin1String("wfwd")) {
        triangle(6, 10, true);
        triangle(16, 10, true);
    } else if (kind == QLatin1String("start")) {
        p.drawRect(QRectF(7, 8, 3, 16));
        triangle(11, 13, false);
    } else if (kind == QLatin1String("end")) {
        triangle(8, 13, true);
        p.drawRect(QRectF(22, 8, 3, 16));
    } else if (kind == QLatin1String("loop")) {
        p.setBrush(Qt::NoBrush);
        p.setPen(QPen(colour, 2.6));
        p.drawRoundedRect(QRectF(6, 10, 20, 12), 6, 6);
        p.setPen(Qt::NoPen);
        p.setBrush(colour);
        triangle(17, 7, true);
    }
    return QIcon(pm);
}

}  // namespace

TransportBar::TransportBar(QWidget* parent) : QWidget(parent) {
    auto* row = new QHBoxLayout(this);
    row->setContentsMargins(6, 3, 6, 3);
    row->setSpacing(2);
    const QColor text = palette().color(QPalette::ButtonText);

    auto add = [&](const QString& kind, const QString& tip, auto onClick) {
        QToolButton* b = addButton(kind, tip);
        b->setIcon(glyph(kind, text));
        connect(b, &QToolButton::clicked, this, onClick);
        row->addWidget(b);
        return b;
    };
    add(QStringLiteral("start"), tr("Go to start (Home)"),
        [this]() { Q_EMIT jumpToStartRequested(); });
    add(QStringLiteral("wback"), tr("One window back (Shift+Left)"),
        [this]() { Q_EMIT stepWindowsRequested(-1); });
    add(QStringLiteral("fback"), tr("One frame back (Left)"),
        [this]() { Q_EMIT stepFramesRequested(-1); });
    m_play = add(QStringLiteral("play"), tr("Play / pause (Space)"),
                 [this]() { Q_EMIT playPauseRequested(); });
    m_play->setObjectName(QStringLiteral("play"));
    add(QStringLiteral("ffwd"), tr("One frame forward (Right)"),
        [this]() { Q_EMIT stepFramesRequested(1); });
    add(QStringLiteral("wfwd"), tr("One window forward (Shift+Right)"),
        [this]() { Q_EMIT stepWindowsRequested(1); });
    add(QStringLiteral("end"), tr("Go to end (End)"), [this]() { Q_EMIT jumpToEndRequested(); });

    row->addSpacing(12);
    m_time = new QLabel(this);
    m_time->setObjectName(QStringLiteral("time"));
    QFont mono = font();
    mono.setFamily(QStringLiteral("monospace"));
    mono.setStyleHint(QFont::Monospace);
    m_time->setFont(mono);
    m_time->setToolTip(tr("Playhead time / clip length"));
    row->addWidget(m_time);
    row->addSpacing(8);
    m_frame = new QLabel(this);
    m_frame->setFont(mono);
    QPalette dim = m_frame->palette();
    QColor dimText = dim.color(QPalette::WindowText);
    dimText.setAlpha(150);
    dim.setColor(QPalette::WindowText, dimText);
    m_frame->setPalette(dim);
    row->addWidget(m_frame);

    row->addSpacing(12);
    m_loop = addButton(QStringLiteral("loop"), tr("Loop the selection (L)"));
    m_loop->setObjectName(QStringLiteral("loop"));
    m_loop->setIcon(glyph(QStringLiteral("loop"), text));
    m_loop->setCheckable(true);
    m_loop->setText(tr("loop"));
    m_loop->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
    connect(m_loop, &QToolButton::toggled, this, [this](bool on) { Q_EMIT loopToggled(on); });
    row->addWidget(m_loop);

    row->addStretch(1);
    auto spin = [&](const QString& label, double lo, double hi, double step, double value,
                    const QString& tip) {
        auto* l = new QLabel(label, this);
        row->addWidget(l);
        auto* s = new QDoubleSpinBox(this);
        s->setRange(lo, hi);
        s->setSingleStep(step);
        s->setDecimals(2);
        s->setValue(value);
        s->setToolTip(tip);
        s->setKeyboardTracking(false);
        l->setBuddy(s);
        row->addWidget(s);
        row->addSpacing(8);
        return s;
    };
    m_temperature = spin(tr("temp"), 0.05, 3.0, 0.05, 0.7,
                         tr("Sampling temperature for resampling (lower: more likely tokens)"));
    m_temperature->setObjectName(QStringLiteral("temperature"));
    m_topP =
        spin(tr("top-p"), 0.05, 1.0, 0.05, 0.9,
             tr("Nucleus size for resampling (smallest set of codes with this much probability)"));
    m_topP->setObjectName(QStringLiteral("topP"));
    m_guidance = spin(tr("guide"), 0.0, 10.0, 0.25, 1.0, QString());
    m_guidance->setObjectName(QStringLiteral("guidance"));
    setGuidanceAvailable(true);
    connect(m_temperature, &QDoubleSpinBox::valueChanged, this,
            [this](double v) { Q_EMIT temperatureChanged(v); });
    connect(m_guidance, &QDoubleSpinBox::valueChanged, this,
            [this](double v) { Q_EMIT guidanceChanged(v); });
    connect(m_topP, &QDoubleSpinBox::valueChanged, this,
            [this](double v) { Q_EMIT topPChanged(v); });
    m_seedLabel = new QLabel(this);
    m_seedLabel->setObjectName(QStringLiteral("seed"));
    m_seedLabel->setToolTip(
        tr("Project seed: the same seed, pins and edits give the same performance"));
    m_seedLabel->setTextInteractionFlags(Qt::TextSelectableByMouse);
    row->addWidget(m_seedLabel);
    setSeed(0);
    refreshTime();
    refreshPlayIcon();
}

void TransportBar::changeEvent(QEvent* event) {
    if (event->type() == QEvent::PaletteChange) {
        const QColor text = palette().color(QPalette::ButtonText);
        for (QToolButton* b : findChildren<QToolButton*>())
            if (b != m_play)
                b->setIcon(glyph(b->objectName(), text));
        refreshPlayIcon();
    }
    QWidget::changeEvent(event);
}

QToolButton* TransportBar::addButton(const QString& kind, const QString& tip) {
    auto* b = new QToolButton(this);
    b->setObjectName(kind);
    b->setToolTip(tip);
    b->setAutoRaise(true);
    b->setIconSize(QSize(18, 18));
    b->setFocusPolicy(Qt::NoFocus);
    return b;
}

void TransportBar::setPlaying(bool playing) {
    m_playing = playing;
    refreshPlayIcon();
}

void TransportBar::refreshPlayIcon() {
    m_play->setIcon(glyph(m_playing ? QStringLiteral("pause") : QStringLiteral("play"),
                          palette().color(QPalette::ButtonText)));
}

void TransportBar::setFrameCount(int frames) {
    m_frameCount = std::max(0, frames);
    refreshTime();
}

void TransportBar::setFps(double fps) {
    if (fps > 0 && std::isfinite(fps))
        m_fps = fps;
    refreshTime();
}

void TransportBar::setPosition(int frame) {
    m_position = std::max(0, frame);
    refreshTime();
}

void TransportBar::setLoopEnabled(bool enabled) {
    const QSignalBlocker block(m_loop);
    m_loop->setChecked(enabled);
}

bool TransportBar::loopEnabled() const {
    return m_loop->isChecked();
}

void TransportBar::setTemperature(double temperature) {
    const QSignalBlocker block(m_temperature);
    m_temperature->setValue(temperature);
}

double TransportBar::temperature() const {
    return m_temperature->value();
}

void TransportBar::setTopP(double topP) {
    const QSignalBlocker block(m_topP);
    m_topP->setValue(topP);
}

double TransportBar::topP() const {
    return m_topP->value();
}

void TransportBar::setGuidance(double guidance) {
    const QSignalBlocker block(m_guidance);
    m_guidance->setValue(guidance);
}

double TransportBar::guidance() const {
    return m_guidance->value();
}

void TransportBar::setGuidanceAvailable(bool available) {
    m_guidance->setEnabled(available);
    m_guidance->setToolTip(
        available ? tr("Guidance over the speaker for resampling: how strongly the listener "
                       "answers the speaker (1: plain sampling; above 1: answers more clearly)")
                  : tr("Guidance needs a model trained with a null speaker "
                       "(predictor.speaker_dropout); this model samples plainly"));
}

bool TransportBar::guidanceAvailable() const {
    return m_guidance->isEnabled();
}

void TransportBar::setSeed(uint64_t seed) {
    m_seed = seed;
    m_seedLabel->setText(tr("seed %1").arg(seed));
}

QString TransportBar::formatTime(int frame, double fps) {
    const int64_t centis = int64_t(std::floor(std::max(0, frame) * 100.0 / fps + 1e-6));
    const int64_t minutes = centis / 6000;
    const int64_t seconds = (centis / 100) % 60;
    return QStringLiteral("%1:%2.%3")
        .arg(minutes, 2, 10, QLatin1Char('0'))
        .arg(seconds, 2, 10, QLatin1Char('0'))
        .arg(centis % 100, 2, 10, QLatin1Char('0'));
}

QString TransportBar::timeText() const {
    return m_time->text();
}

void TransportBar::refreshTime() {
    m_time->setText(formatTime(m_position, m_fps) + QStringLiteral(" / ") +
                    formatTime(m_frameCount, m_fps));
    m_frame->setText(tr("fr %1").arg(m_position));
}

}  // namespace ls::widgets
