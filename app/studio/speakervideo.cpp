#include "app/studio/speakervideo.h"

#include "app/studio/playback.h"
#include "app/studio/studiodocument.h"
#include "app/studio/studiostatusbar.h"
#include "widgets/video/videoview.h"

namespace ls::studio {

SpeakerVideo::SpeakerVideo(StudioDocument* document, Playback* playback, StudioStatusBar* status,
                           QWidget* parent)
    : QObject(parent), m_doc(document), m_status(status) {
    m_view = new widgets::VideoView(parent);
    m_view->setPlaceholderText(tr("Speaker video\n(open a clip)"));
    connect(m_doc, &StudioDocument::sessionReplaced, this, &SpeakerVideo::onSessionReplaced);
    connect(playback, &Playback::frameChanged, this, &SpeakerVideo::showFrame);
}

void SpeakerVideo::onSessionReplaced() {
    m_reader.reset();
    m_view->clear();
    const Clip& clip = m_doc->session()->clip();
    if (!clip.sources.video.empty()) {
        auto reader = VideoReader::open(clip.sources.video);
        if (reader.ok())
            m_reader.emplace(std::move(*reader));
        else
            m_status->showMessage(QString::fromStdString(reader.error().message), 8000);
    }
    if (!m_reader)
        m_view->setPlaceholderText(tr("No speaker video\n(audio-only clip)"));
    showFrame(0);  // a new session starts at frame 0
}

void SpeakerVideo::showFrame(int frame) {
    if (m_reader) {
        auto picture = m_reader->frameAtTime(frame / kDefaultFps);
        if (picture.ok())
            m_view->setFrame(*picture);
    }
    m_view->setFrameNumber(frame);
}

}  // namespace ls::studio
