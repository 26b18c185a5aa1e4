#pragma once

#include <QList>
#include <QObject>

#include "widgets/timeline/tokenalternative.h"

namespace ls::widgets {
class TimeAxis;
class TimelinePanel;
class TransportBar;
}  // namespace ls::widgets

namespace ls::studio {

class ListenerView;
class Playback;
class StudioDocument;
class StudioStatusBar;
class TakesPanel;

// Editing the token track window by window: the selection (the time axis's, else the window
// under the playhead), the token row and its probability heatmap, the Takes dock (previews
// through the document, choices as edits), resampling, pins, tokens set by hand, the
// transport's sampling parameters over the selection, stepping and looping by window. Turns
// the widgets' intents into document edits and keeps the token row in step with the document.
class WindowEditor final : public QObject {
    Q_OBJECT
public:
    WindowEditor(StudioDocument* document, widgets::TimeAxis* axis,
                 widgets::TimelinePanel* timeline, widgets::TransportBar* transport,
                 Playback* playback, ListenerView* listener, StudioStatusBar* status,
                 QWidget* parent);

    TakesPanel* takesPanel() const { return m_takes; }
    QList<int> selection() const;
    void selectWindows(const QList<int>& windows);
    // Shows the takes of `window` in the Takes dock and moves the playhead there.
    void openTakes(int window);
    // R: resamples the selection; says so when a window cannot move (its code holds more
    // probability than top-p).
    void resampleSelection();
    void togglePinSelection();
    // I: intensity and smoothing over the selected windows' frames (IntensityDialog).
    void adjustSelection();
    // S: steering by intent over the selected windows (SteerDialog).
    void steerSelection();
    // Removes the intensity and smoothing of every range that overlaps the selection.
    void clearSelectionAdjustments();
    // The selection as frames [begin, end) (the last window clamped to the clip).
    std::pair<int, int> selectionFrames() const;
    // K: asks for the code of the first selected window.
    void setTokenByHand();
    // Key 1-9: chooses that take of the window in the Takes dock.
    void chooseTake(int index);
    void stepFrames(int delta);
    void stepWindows(int delta);
    // Loops the selected windows (or stops looping) in playback and on the time axis.
    void setLooping(bool on);

private:
    void previewTake(int window, int index);
    void applySampling();
    void refreshTokenRow(const std::vector<int>& windows, bool all);
    void onTokensChanged(const std::vector<int>& windows);
    // The token row's bands for the session's intensity and smoothing ranges.
    void refreshAdjustedRanges();

    StudioDocument* m_doc;
    widgets::TimeAxis* m_axis;
    widgets::TimelinePanel* m_timeline;
    widgets::TransportBar* m_transport;
    Playback* m_playback;
    ListenerView* m_listener;
    StudioStatusBar* m_status;
    QWidget* m_parent;
    TakesPanel* m_takes = nullptr;
    widgets::WindowAlternatives m_alternatives;
    int m_moreRound = 0;
};

}  // namespace ls::studio
