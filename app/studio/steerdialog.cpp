#include "app/studio/steerdialog.h"

#include <cmath>

#include <QDialogButtonBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSlider>
#include <QVBoxLayout>

#include "app/studio/studiodocument.h"

namespace ls::studio {

SteerDialog::SteerDialog(StudioDocument* document, int beginWindow, int endWindow, QWidget* parent)
    : LiveEditDialog(document, parent), m_begin(beginWindow), m_end(endWindow) {
    setWindowTitle(tr("Steer Selection"));
    std::array<double, kIntents> start{};
    if (const Session* s = document->session(); s && beginWindow < s->windowCount())
        start = s->sampling(beginWindow).steer;
    const QString names[kIntents] = {tr("More &nods"), tr("More &smiles"), tr("More &brow raises"),
                                     tr("&Calmer")};
    const QString tips[kIntents] = {
        tr("Favours codes that turn the head's pitch from window to window"),
        tr("Favours codes with a smile (negative: away from smiles)"),
        tr("Favours codes with raised brows"),
        tr("Favours codes near the codebook's middle pose with little motion of their own")};
    auto* form = new QFormLayout;
    for (int i = 0; i < kIntents; ++i) {
        auto* slider = new QSlider(Qt::Horizontal, this);
        slider->setRange(-int(kMaxSteer * 10), int(kMaxSteer * 10));
        slider->setPageStep(5);
        slider->setTickInterval(10);
        slider->setTickPosition(QSlider::TicksBelow);
        slider->setMinimumWidth(260);
        slider->setToolTip(tips[i]);
        slider->setValue(int(std::lround(start[size_t(i)] * 10)));
        auto* value = new QLabel(this);
        value->setMinimumWidth(40);
        auto* row = new QWidget(this);
        auto* h = new QHBoxLayout(row);
        h->setContentsMargins(0, 0, 0, 0);
        h->addWidget(slider, 1);
        h->addWidget(value);
        form->addRow(names[i], row);
        m_sliders[size_t(i)] = slider;
        m_values[size_t(i)] = value;
        connect(slider, &QSlider::valueChanged, this, [this]() {
            if (!m_setting)
                apply(false);
        });
    }
    m_summary = new QLabel(this);
    m_summary->setWordWrap(true);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
    QPushButton* draw = buttons->addButton(tr("New &Draw"), QDialogButtonBox::ActionRole);
    draw->setToolTip(tr("New seeds for the unpinned windows, with these strengths"));
    connect(draw, &QPushButton::clicked, this, &SteerDialog::redraw);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    auto* layout = new QVBoxLayout(this);
    layout->addLayout(form);
    layout->addWidget(m_summary);
    layout->addWidget(buttons);
    updateLabels();
}

std::array<double, kIntents> SteerDialog::strengths() const {
    std::array<double, kIntents> out{};
    for (int i = 0; i < kIntents; ++i)
        out[size_t(i)] = m_sliders[size_t(i)]->value() / 10.0;
    return out;
}

void SteerDialog::setStrengths(const std::array<double, kIntents>& strengths) {
    m_setting = true;
    for (int i = 0; i < kIntents; ++i)
        m_sliders[size_t(i)]->setValue(int(std::lround(strengths[size_t(i)] * 10)));
    m_setting = false;
    apply(false);
}

void SteerDialog::redraw() {
    apply(true);
}

void SteerDialog::apply(bool redraw) {
    updateLabels();
    document()->liveEdit(StudioDocument::steerOperation(m_begin, m_end, strengths(), redraw));
}

QString SteerDialog::editText() const {
    const QString described = steeringText(strengths());
    return described.isEmpty()
               ? tr("Steering off, windows %1-%2").arg(m_begin).arg(m_end - 1)
               : tr("Steer %1, windows %2-%3").arg(described).arg(m_begin).arg(m_end - 1);
}

void SteerDialog::updateLabels() {
    const std::array<double, kIntents> s = strengths();
    bool any = false;
    for (int i = 0; i < kIntents; ++i) {
        m_values[size_t(i)]->setText(
            QStringLiteral("%1%2").arg(s[size_t(i)] > 0 ? "+" : "").arg(s[size_t(i)], 0, 'f', 1));
        any = any || s[size_t(i)] != 0.0;
    }
    const double fps = kDefaultFps;
    m_summary->setText(
        tr("Windows %1-%2 (%3-%4 s)%5. A strength s multiplies a code's probability by "
           "e^(s z / T), z how strongly the code shows the intent, T the temperature; pinned "
           "windows keep their codes.")
            .arg(m_begin)
            .arg(m_end - 1)
            .arg(m_begin * kWindowFrames / fps, 0, 'f', 1)
            .arg(m_end * kWindowFrames / fps, 0, 'f', 1)
            .arg(any ? QString() : tr(", unsteered")));
}

}  // namespace ls::studio
