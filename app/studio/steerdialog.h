#pragma once

#include <array>

#include "app/studio/liveeditdialog.h"
#include "core/types/tokentrack.h"

class QLabel;
class QSlider;

namespace ls::studio {

class StudioDocument;

// Edit > Steer Selection (S): reweight the predictor's distribution over the selected windows
// toward (or away from) nods, smiles, brow raises and calm (SamplingParams::steer, docs/studio.md
// "Steering"). Every change re-derives the windows at once, with their seeds, so the views
// follow the sliders; New Draw gives the unpinned windows new seeds. OK makes everything done
// while the dialog was open one undo step; Cancel takes it back. Pinned windows keep their
// codes.
class SteerDialog final : public LiveEditDialog {
    Q_OBJECT
public:
    // Windows [beginWindow, endWindow).
    SteerDialog(StudioDocument* document, int beginWindow, int endWindow, QWidget* parent);

    std::array<double, kIntents> strengths() const;
    // Sets the sliders (and so applies), for tests and scripted use.
    void setStrengths(const std::array<double, kIntents>& strengths);
    // A fresh draw of the unpinned windows with the current strengths.
    void redraw();

protected:
    QString editText() const override;

private:
    void apply(bool redraw);
    void updateLabels();

    int m_begin, m_end;
    std::array<QSlider*, kIntents> m_sliders{};
    std::array<QLabel*, kIntents> m_values{};
    QLabel* m_summary;
    bool m_setting = false;
};

}  // namespace ls::studio
