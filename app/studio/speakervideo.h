#pragma once

#include <optional>

#include <QObject>

#include "core/media/videoreader.h"

namespace ls::widgets {
class VideoView;
}

namespace ls::studio {

class Playback;
class StudioDocument;
class StudioStatusBar;

// The speaker's video beside the listener: opened with each session (a placeholder for an
// audio-only clip), showing the frame at the play position.
class SpeakerVideo final : public QObject {
    Q_OBJECT
public:
    SpeakerVideo(StudioDocument* document, Playback* playback, StudioStatusBar* status,
                 QWidget* parent);

    widgets::VideoView* view() const { return m_view; }
    // The decoded video's height in pixels; 0 without a video.
    int height() const { return m_reader ? m_reader->height() : 0; }

private:
    void onSessionReplaced();
    void showFrame(int frame);

    StudioDocument* m_doc;
    StudioStatusBar* m_status;
    widgets::VideoView* m_view = nullptr;
    std::optional<VideoReader> m_reader;
};

}  // namespace ls::studio
