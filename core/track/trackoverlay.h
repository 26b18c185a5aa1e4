#pragma once

#include <utility>
#include <vector>

#include "core/media/videoreader.h"
#include "core/track/speakertracker.h"

namespace ls {

// Draws what the tracker saw onto a video frame, for the debug video of `listener-cli track`:
// the face model's posed mesh outline (silhouette edges and the fitted landmark contours,
// yellow), the detected landmarks (green dots; red when the frame was marked missing), the
// shape predictor's box (blue) and a coverage bar of the confidence. Eigen only.
class TrackOverlay final {
public:
    explicit TrackOverlay(const MotionFitter& fitter);

    // Draws frame `t` of `track` onto `frame` (packed RGB of the tracked video's size).
    void draw(VideoFrame& frame, const SpeakerTrack& track, int t) const;

private:
    const MotionFitter& m_fitter;
    // Every mesh edge once, with the one or two triangles that share it.
    struct Edge {
        int a, b, left, right;
    };
    std::vector<Edge> m_edges;
};

}  // namespace ls
