#pragma once

#include <string>

#include <Eigen/Core>

#include "core/audio/audiobuffer.h"
#include "core/base/json.h"

namespace ls {

// Our exact log-mel recipe (docs/audio-features.md). Defaults follow the authors'
// description: 16 kHz, 25 ms Hann window (400), 10 ms hop (160), n_fft 512, 128 Slaney-style
// triangular mel filters from fMin to fMax, power spectrum; then `scale` ("log":
// 10*log10(max(p, 1e-10)) floored at max - topDb over the whole input; "power": raw power); then
// linearly resampled in time to `framesPerMotionFrame` frames per motion frame at `motionFps`
// (4 x 30 = 120 Hz). JSON keys are snake_case: sample_rate, win_length, hop_length, n_fft,
// n_mels, f_min, f_max, scale, top_db, frames_per_motion_frame, motion_fps.
struct MelConfig {
    int sampleRate = kModelSampleRate;
    int winLength = 400;
    int hopLength = 160;
    int nFft = 512;
    int nMels = 128;
    double fMin = 0.0;
    double fMax = 8000.0;
    std::string scale = "log";
    double topDb = 80.0;
    int framesPerMotionFrame = 4;
    double motionFps = 30.0;

    Json toJson() const;
    // Missing keys keep their defaults; wrong types or values give a Value error naming the key.
    static Result<MelConfig> fromJson(const Json& json, const std::string& where);
    Status validate(const std::string& where) const;
};

class MelSpectrogram final {
public:
    // Throws std::invalid_argument when config.validate() fails (validate untrusted configs
    // first: a bad config here is a programming error).
    explicit MelSpectrogram(MelConfig config = {});
    const MelConfig& config() const { return m_config; }
    // The triangular filter bank, nMels x (nFft/2 + 1), librosa.filters.mel(norm="slaney").
    const Eigen::MatrixXf& filters() const { return m_filters; }

    // STFT-rate features: frames x nMels with frames = 1 + samples / hop (centre padded).
    // Audio at another rate is resampled to config().sampleRate first.
    Eigen::MatrixXf compute(const AudioBuffer& audio) const;
    // Motion-aligned features: (framesPerMotionFrame * motionFrames) x nMels; row r covers
    // time r / (framesPerMotionFrame * motionFps) seconds. Audio shorter than the motion is
    // padded with silence.
    Eigen::MatrixXf computeForMotion(const AudioBuffer& audio, int motionFrames) const;

private:
    using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    // STFT-rate features of x[0, n) followed by silence up to `length` samples, at the config's
    // rate.
    RowMatrix melRows(const float* x, int64_t n, int64_t length) const;

    MelConfig m_config;
    Eigen::MatrixXf m_filters;  // nMels x (nFft/2 + 1)
};

}  // namespace ls
