#pragma once

#include <memory>
#include <vector>

#include <QElapsedTimer>
#include <QObject>
#include <QTimer>

class QAudioSink;
class QBuffer;

namespace ls::studio {

// The shared play clock: plays the clip's audio through Qt Multimedia and reports the current
// motion frame (30 fps) about 60 times a second. Without an audio device (no sound server, a
// test machine) it plays silently on a wall clock, so everything else behaves the same.
class Playback final : public QObject {
    Q_OBJECT
public:
    explicit Playback(QObject* parent = nullptr);
    ~Playback() override;

    // Mono float samples at `sampleRate`; `frames` motion frames at `fps`.
    void setClip(const std::vector<float>& samples, int sampleRate, int frames, double fps);
    void clear();

    bool isPlaying() const { return m_playing; }
    int frame() const;
    int frameCount() const { return m_frames; }
    bool hasAudioOutput() const { return m_audioOk; }
    // Loop [begin, end) while playing; begin >= end turns looping off.
    void setLoop(int begin, int end);
    bool isLooping() const { return m_loopBegin < m_loopEnd; }

public Q_SLOTS:
    void play();
    void pause();
    void togglePlay();
    void seek(int frame);

Q_SIGNALS:
    void frameChanged(int frame);
    // While playing, on every tick (~60 Hz): the exact position in frames (fractional), for
    // views that draw between motion frames (the 3D listener).
    void positionChanged(double frame);
    void playingChanged(bool playing);

private:
    void tick();
    void startAudio(int frame);
    void stopAudio();

    QTimer m_timer;
    QElapsedTimer m_clock;
    QByteArray m_pcm;  // 16-bit mono at m_rate
    std::unique_ptr<QBuffer> m_buffer;
    QAudioSink* m_sink = nullptr;
    int m_rate = 16000;
    int m_frames = 0;
    double m_fps = 30.0;
    bool m_playing = false;
    bool m_audioOk = true;
    int m_startFrame = 0;
    int m_frame = 0;
    int m_loopBegin = 0, m_loopEnd = 0;
};

}  // namespace ls::studio
