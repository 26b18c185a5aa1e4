#pragma once

#include <QWidget>

#include <cstdint>

class QDoubleSpinBox;
class QLabel;
class QToolButton;

namespace ls::widgets {

// The transport row (STUDIO.md): |<  <<  <  play  >  >>  >|, the time "mm:ss.cc / mm:ss.cc"
// and frame number, a loop toggle, the sampling settings (temperature, top-p, guidance) and the
// project seed. It holds display state only; every user action is an intent signal, and the setters
// (called by the app to reflect its state) never emit them.
class TransportBar final : public QWidget {
    Q_OBJECT
public:
    explicit TransportBar(QWidget* parent = nullptr);

    // Reflect the app's state (no signals are emitted).
    void setPlaying(bool playing);
    bool isPlaying() const { return m_playing; }
    void setFrameCount(int frames);
    void setFps(double fps);
    void setPosition(int frame);
    int position() const { return m_position; }
    void setLoopEnabled(bool enabled);
    bool loopEnabled() const;
    void setTemperature(double temperature);  // shown with 2 decimals, 0.05..3.00
    double temperature() const;
    void setTopP(double topP);  // 0.05..1.00
    double topP() const;
    void setGuidance(double guidance);  // 0.00..10.00
    double guidance() const;
    // Whether the model can use guidance (it was trained with a null speaker); when it cannot,
    // the box is disabled and its tooltip says why.
    void setGuidanceAvailable(bool available);
    bool guidanceAvailable() const;
    void setSeed(uint64_t seed);
    uint64_t seed() const { return m_seed; }

    // The time text as shown, e.g. "00:12.40 / 00:58.00".
    QString timeText() const;
    // "mm:ss.cc" for `frame` at `fps` (centiseconds truncated, so frame 30 at 30 fps is 00:01.00).
    static QString formatTime(int frame, double fps);

Q_SIGNALS:
    void playPauseRequested();
    void stepFramesRequested(int delta);   // -1 / +1
    void stepWindowsRequested(int delta);  // -1 / +1
    void jumpToStartRequested();
    void jumpToEndRequested();
    void loopToggled(bool enabled);
    void temperatureChanged(double temperature);
    void topPChanged(double topP);
    void guidanceChanged(double guidance);

protected:
    // Redraws the glyphs in the new text colour (the style may be applied after construction).
    void changeEvent(QEvent* event) override;

private:
    QToolButton* addButton(const QString& glyph, const QString& tip);
    void refreshTime();
    void refreshPlayIcon();

    QToolButton* m_play = nullptr;
    QToolButton* m_loop = nullptr;
    QLabel* m_time = nullptr;
    QLabel* m_frame = nullptr;
    QDoubleSpinBox* m_temperature = nullptr;
    QDoubleSpinBox* m_topP = nullptr;
    QDoubleSpinBox* m_guidance = nullptr;
    QLabel* m_seedLabel = nullptr;
    bool m_playing = false;
    int m_frameCount = 0;
    double m_fps = 30.0;
    int m_position = 0;
    uint64_t m_seed = 0;
};

}  // namespace ls::widgets
