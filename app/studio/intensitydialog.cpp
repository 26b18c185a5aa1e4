#include "app/studio/intensitydialog.h"

#include <cmath>

#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSlider>
#include <QSpinBox>
#include <QVBoxLayout>

#include "app/studio/studiodocument.h"

namespace ls::studio {

namespace {

QSlider* percentSlider(QWidget* parent) {
    auto* s = new QSlider(Qt::Horizontal, parent);
    s->setRange(0, int(MotionAdjustment::kMaxGain * 100));
    s->setSingleStep(5);
    s->setPageStep(25);
    s->setTickInterval(50);
    s->setTickPosition(QSlider::TicksBelow);
    s->setMinimumWidth(260);
    return s;
}

}  // namespace

IntensityDialog::IntensityDialog(StudioDocument* document, int beginFrame, int endFrame,
                                 QWidget* parent)
    : LiveEditDialog(document, parent) {
    setWindowTitle(tr("Intensity and Smoothing"));
    m_base.begin = beginFrame;
    m_base.end = endFrame;
    if (const Session* s = document->session())
        m_list = s->adjustments();
    for (size_t i = 0; i < m_list.size() && m_index < 0; ++i)
        if (m_list[i].begin == beginFrame && m_list[i].end == endFrame) {
            m_index = int(i);
            m_base = m_list[i];
        }

    m_face = percentSlider(this);
    m_head = percentSlider(this);
    m_faceValue = new QLabel(this);
    m_headValue = new QLabel(this);
    for (QLabel* l : {m_faceValue, m_headValue})
        l->setMinimumWidth(48);
    m_smoothing = new QDoubleSpinBox(this);
    m_smoothing->setRange(0.0, MotionAdjustment::kMaxSmoothing);
    m_smoothing->setSingleStep(0.5);
    m_smoothing->setDecimals(1);
    m_smoothing->setSuffix(tr(" frames"));
    m_smoothing->setSpecialValueText(tr("none"));
    m_smoothing->setToolTip(tr("Gaussian smoothing along time: sigma in frames"));
    m_edge = new QSpinBox(this);
    m_edge->setRange(0, MotionAdjustment::kMaxEdge);
    m_edge->setSuffix(tr(" frames"));
    m_edge->setToolTip(
        tr("The change fades in before the range and out after it over this many "
           "frames, so no jump appears"));
    m_face->setValue(int(std::lround(m_base.expressionGain * 100)));
    m_head->setValue(int(std::lround(m_base.rotationGain * 100)));
    m_smoothing->setValue(m_base.smoothingFrames);
    m_edge->setValue(m_base.edgeFrames);

    auto row = [this](QSlider* slider, QLabel* value) {
        auto* w = new QWidget(this);
        auto* h = new QHBoxLayout(w);
        h->setContentsMargins(0, 0, 0, 0);
        h->addWidget(slider, 1);
        h->addWidget(value);
        return w;
    };
    auto* form = new QFormLayout;
    form->addRow(tr("&Face (expression, jaw):"), row(m_face, m_faceValue));
    form->addRow(tr("&Head (rotation):"), row(m_head, m_headValue));
    form->addRow(tr("&Smoothing:"), m_smoothing);
    form->addRow(tr("Soft &edges:"), m_edge);
    m_summary = new QLabel(this);
    m_summary->setWordWrap(true);
    auto* buttons = new QDialogButtonBox(
        QDialogButtonBox::Ok | QDialogButtonBox::Cancel | QDialogButtonBox::RestoreDefaults, this);
    buttons->button(QDialogButtonBox::RestoreDefaults)->setText(tr("&Reset"));
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    connect(buttons->button(QDialogButtonBox::RestoreDefaults), &QPushButton::clicked, this,
            [this]() { setValues(1.0, 1.0, 0.0, m_edge->value()); });
    auto* layout = new QVBoxLayout(this);
    layout->addLayout(form);
    layout->addWidget(m_summary);
    layout->addWidget(buttons);

    connect(m_face, &QSlider::valueChanged, this, &IntensityDialog::apply);
    connect(m_head, &QSlider::valueChanged, this, &IntensityDialog::apply);
    connect(m_smoothing, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
            &IntensityDialog::apply);
    connect(m_edge, qOverload<int>(&QSpinBox::valueChanged), this, &IntensityDialog::apply);
    updateSummary();
}

MotionAdjustment IntensityDialog::adjustment() const {
    MotionAdjustment a = m_base;
    a.expressionGain = m_face->value() / 100.0;
    a.rotationGain = m_head->value() / 100.0;
    a.smoothingFrames = m_smoothing->value();
    a.edgeFrames = m_edge->value();
    return a;
}

void IntensityDialog::setValues(double expressionGain, double rotationGain, double smoothingFrames,
                                int edgeFrames) {
    m_face->setValue(int(std::lround(expressionGain * 100)));
    m_head->setValue(int(std::lround(rotationGain * 100)));
    m_smoothing->setValue(smoothingFrames);
    m_edge->setValue(edgeFrames);
}

void IntensityDialog::apply() {
    updateSummary();
    std::vector<MotionAdjustment> list = m_list;
    const MotionAdjustment a = adjustment();
    // In place, so the order of overlapping adjustments stays as it was.
    if (m_index >= 0) {
        if (a.identity())
            list.erase(list.begin() + m_index);
        else
            list[size_t(m_index)] = a;
    } else if (!a.identity()) {
        list.push_back(a);
    }
    document()->liveEdit(StudioDocument::adjustmentsOperation(std::move(list)));
}

QString IntensityDialog::editText() const {
    const MotionAdjustment a = adjustment();
    const double fps = kDefaultFps;
    return tr("Intensity and smoothing, %1-%2 s")
        .arg(a.begin / fps, 0, 'f', 1)
        .arg(a.end / fps, 0, 'f', 1);
}

void IntensityDialog::updateSummary() {
    m_faceValue->setText(QStringLiteral("%1%").arg(m_face->value()));
    m_headValue->setText(QStringLiteral("%1%").arg(m_head->value()));
    const MotionAdjustment a = adjustment();
    const double fps = kDefaultFps;
    m_summary->setText(
        a.identity()
            ? tr("Frames %1-%2 (%3-%4 s) as generated.")
                  .arg(a.begin)
                  .arg(a.end - 1)
                  .arg(a.begin / fps, 0, 'f', 2)
                  .arg(a.end / fps, 0, 'f', 2)
            : tr("Frames %1-%2 (%3-%4 s): the face's deviation from rest x%5, the head's x%6%7; "
                 "fading over %8 frames on each side. Applies to the views and every export.")
                  .arg(a.begin)
                  .arg(a.end - 1)
                  .arg(a.begin / fps, 0, 'f', 2)
                  .arg(a.end / fps, 0, 'f', 2)
                  .arg(a.expressionGain, 0, 'f', 2)
                  .arg(a.rotationGain, 0, 'f', 2)
                  .arg(a.smoothingFrames > 0
                           ? tr(", smoothed (sigma %1 frames)").arg(a.smoothingFrames, 0, 'f', 1)
                           : QString())
                  .arg(a.edgeFrames));
}

}  // namespace ls::studio
