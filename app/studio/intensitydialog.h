#pragma once

#include "app/studio/liveeditdialog.h"

#include "core/motion/adjustment.h"

class QDoubleSpinBox;
class QLabel;
class QSlider;
class QSpinBox;

namespace ls::studio {

class StudioDocument;

// Edit > Intensity and Smoothing (I): a gain on the deviation from rest for the face and for
// the head, and a smoothing, over a range of frames (the selected windows), with soft edges.
// Every change applies at once, so the 3D view and the plots follow the sliders; OK makes them
// one undo step, Cancel takes them back. Opening it on a
// range that already has an adjustment edits that one in place; setting everything back to
// 100% and no smoothing removes it.
class IntensityDialog final : public LiveEditDialog {
    Q_OBJECT
public:
    IntensityDialog(StudioDocument* document, int beginFrame, int endFrame, QWidget* parent);

    // The adjustment the controls describe (for tests).
    MotionAdjustment adjustment() const;
    // Sets the controls (and so applies), for tests and scripted use.
    void setValues(double expressionGain, double rotationGain, double smoothingFrames,
                   int edgeFrames);

protected:
    QString editText() const override;

private:
    void apply();
    void updateSummary();

    MotionAdjustment m_base;
    std::vector<MotionAdjustment> m_list;  // the session's list when the dialog opened
    int m_index = -1;                      // this range's entry in it, -1: a new one
    QSlider* m_face;
    QSlider* m_head;
    QDoubleSpinBox* m_smoothing;
    QSpinBox* m_edge;
    QLabel* m_faceValue;
    QLabel* m_headValue;
    QLabel* m_summary;
};

}  // namespace ls::studio
