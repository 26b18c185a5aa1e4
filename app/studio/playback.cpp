#include "app/studio/playback.h"

#include <algorithm>
#include <cmath>

#include <QAudioDevice>
#include <QAudioFormat>
#include <QAudioSink>
#include <QBuffer>
#include <QMediaDevices>

namespace ls::studio {

Playback::Playback(QObject* parent) : QObject(parent) {
    m_timer.setInterval(16);
    m_timer.setTimerType(Qt::PreciseTimer);
    connect(&m_timer, &QTimer::timeout, this, &Playback::tick);
}

Playback::~Playback() {
    stopAudio();
}

void Playback::setClip(const std::vector<float>& samples, int sampleRate, int frames, double fps) {
    pause();
    m_rate = sampleRate;
    m_frames = frames;
    m_fps = fps;
    m_pcm.resize(qsizetype(samples.size() * 2));
    auto* out = reinterpret_cast<int16_t*>(m_pcm.data());
    for (size_t i = 0; i < samples.size(); ++i)
        out[i] = int16_t(std::lround(std::clamp(samples[i], -1.0f, 1.0f) * 32767.0f));
    m_loopBegin = m_loopEnd = 0;
    seek(0);
}

void Playback::clear() {
    setClip({}, m_rate, 0, m_fps);
}

int Playback::frame() const {
    return m_frame;
}

void Playback::setLoop(int begin, int end) {
    m_loopBegin = std::max(0, begin);
    m_loopEnd = std::min(end, m_frames);
}

void Playback::play() {
    if (m_playing || m_frames <= 0)
        return;
    if (m_frame >= m_frames - 1)
        m_frame = isLooping() ? m_loopBegin : 0;
    m_playing = true;
    m_startFrame = m_frame;
    m_clock.start();
    startAudio(m_frame);
    m_timer.start();
    Q_EMIT playingChanged(true);
}

void Playback::pause() {
    if (!m_playing)
        return;
    m_playing = false;
    m_timer.stop();
    stopAudio();
    Q_EMIT playingChanged(false);
}

void Playback::togglePlay() {
    m_playing ? pause() : play();
}

void Playback::seek(int frame) {
    frame = std::clamp(frame, 0, std::max(0, m_frames - 1));
    const bool wasPlaying = m_playing;
    if (wasPlaying) {
        stopAudio();
        m_startFrame = frame;
        m_clock.start();
        startAudio(frame);
    }
    if (frame != m_frame) {
        m_frame = frame;
        Q_EMIT frameChanged(frame);
    }
}

void Playback::startAudio(int frame) {
    if (!m_audioOk || m_pcm.isEmpty())
        return;
    const QAudioDevice device = QMediaDevices::defaultAudioOutput();
    if (device.isNull()) {
        m_audioOk = false;
        return;
    }
    QAudioFormat format;
    format.setSampleRate(m_rate);
    format.setChannelCount(1);
    format.setSampleFormat(QAudioFormat::Int16);
    if (!device.isFormatSupported(format)) {
        m_audioOk = false;
        return;
    }
    m_buffer = std::make_unique<QBuffer>(&m_pcm);
    m_buffer->open(QIODevice::ReadOnly);
    const qint64 offset = qint64(std::llround(frame / m_fps * m_rate)) * 2;
    m_buffer->seek(std::min<qint64>(offset, m_pcm.size()));
    m_sink = new QAudioSink(device, format, this);
    m_sink->start(m_buffer.get());
    if (m_sink->error() != QAudio::NoError) {
        // No sound server or device: play silently on the wall clock.
        m_audioOk = false;
        stopAudio();
    }
}

void Playback::stopAudio() {
    if (m_sink) {
        m_sink->stop();
        delete m_sink;
        m_sink = nullptr;
    }
    m_buffer.reset();
}

void Playback::tick() {
    if (!m_playing)
        return;
    // The wall clock since play()/seek(); the audio device follows the same timeline (its own
    // latency is small against a 33 ms frame).
    const double seconds = m_clock.nsecsElapsed() * 1e-9;
    int frame = m_startFrame + int(std::floor(seconds * m_fps));
    if (isLooping() && frame >= m_loopEnd) {
        seek(m_loopBegin);
        return;
    }
    if (frame >= m_frames) {
        frame = m_frames - 1;
        if (frame != m_frame) {
            m_frame = frame;
            Q_EMIT frameChanged(frame);
        }
        pause();
        return;
    }
    if (frame != m_frame) {
        m_frame = frame;
        Q_EMIT frameChanged(frame);
    }
    Q_EMIT positionChanged(m_startFrame + seconds * m_fps);
}

}  // namespace ls::studio
