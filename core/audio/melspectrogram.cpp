#include "core/audio/melspectrogram.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include <kiss_fftr.h>

namespace ls {

namespace {

// Slaney's auditory-toolbox mel scale (librosa's default, htk=False): linear below 1 kHz,
// logarithmic above.
constexpr double kMelLinearStep = 200.0 / 3.0;
constexpr double kMelLogMinHz = 1000.0;
constexpr double kMelLogMin = kMelLogMinHz / kMelLinearStep;  // 15
const double kMelLogStep = std::log(6.4) / 27.0;

double hzToMel(double hz) {
    if (hz < kMelLogMinHz)
        return hz / kMelLinearStep;
    return kMelLogMin + std::log(hz / kMelLogMinHz) / kMelLogStep;
}

double melToHz(double mel) {
    if (mel < kMelLogMin)
        return mel * kMelLinearStep;
    return kMelLogMinHz * std::exp(kMelLogStep * (mel - kMelLogMin));
}

constexpr double kPowerFloor = 1e-10;

// Index into a signal of length n extended by reflection without repeating the edge sample
// (numpy's "reflect"), for any offset.
int64_t reflectIndex(int64_t i, int64_t n) {
    if (n == 1)
        return 0;
    const int64_t period = 2 * (n - 1);
    i %= period;
    if (i < 0)
        i += period;
    return i < n ? i : period - i;
}

struct KissFftrDeleter {
    void operator()(kiss_fftr_cfg cfg) const { kiss_fftr_free(cfg); }
};

// Column ranges of the non-zero filter weights: a mel band touches a few FFT bins only, so
// applying the bank sparsely is ~10x cheaper than the dense product.
struct SparseBand {
    int first = 0;
    std::vector<float> weights;
};

Error valueError(const std::string& where, const std::string& key, const std::string& what) {
    return makeError(ErrorCode::Value, where + ": field '" + key + "': " + what);
}

Status readInt(const Json& json, const char* key, const std::string& where, int* out) {
    auto it = json.find(key);
    if (it == json.end())
        return {};
    if (!it->is_number()) {
        return valueError(where, key, "expected integer, found " + jsonTypeName(*it));
    }
    const double v = it->get<double>();
    if (!std::isfinite(v) || v != std::floor(v) || std::abs(v) > 1e9) {
        return valueError(where, key, "expected integer, found " + it->dump());
    }
    *out = int(v);
    return {};
}

Status readDouble(const Json& json, const char* key, const std::string& where, double* out) {
    auto it = json.find(key);
    if (it == json.end())
        return {};
    if (!it->is_number()) {
        return valueError(where, key, "expected number, found " + jsonTypeName(*it));
    }
    const double v = it->get<double>();
    if (!std::isfinite(v))
        return valueError(where, key, "expected finite number");
    *out = v;
    return {};
}

}  // namespace

Json MelConfig::toJson() const {
    return Json{{"sample_rate", sampleRate},
                {"win_length", winLength},
                {"hop_length", hopLength},
                {"n_fft", nFft},
                {"n_mels", nMels},
                {"f_min", fMin},
                {"f_max", fMax},
                {"scale", scale},
                {"top_db", topDb},
                {"frames_per_motion_frame", framesPerMotionFrame},
                {"motion_fps", motionFps}};
}

Result<MelConfig> MelConfig::fromJson(const Json& json, const std::string& where) {
    if (!json.is_object()) {
        return makeError(ErrorCode::Value,
                         where + ": expected mel config object, found " + jsonTypeName(json));
    }
    MelConfig c;
    LS_TRY(readInt(json, "sample_rate", where, &c.sampleRate));
    LS_TRY(readInt(json, "win_length", where, &c.winLength));
    LS_TRY(readInt(json, "hop_length", where, &c.hopLength));
    LS_TRY(readInt(json, "n_fft", where, &c.nFft));
    LS_TRY(readInt(json, "n_mels", where, &c.nMels));
    LS_TRY(readDouble(json, "f_min", where, &c.fMin));
    LS_TRY(readDouble(json, "f_max", where, &c.fMax));
    if (auto it = json.find("scale"); it != json.end()) {
        if (!it->is_string()) {
            return valueError(where, "scale", "expected string, found " + jsonTypeName(*it));
        }
        c.scale = it->get<std::string>();
    }
    LS_TRY(readDouble(json, "top_db", where, &c.topDb));
    LS_TRY(readInt(json, "frames_per_motion_frame", where, &c.framesPerMotionFrame));
    LS_TRY(readDouble(json, "motion_fps", where, &c.motionFps));
    LS_TRY(c.validate(where));
    return c;
}

Status MelConfig::validate(const std::string& where) const {
    auto positive = [&](const char* key, double v) -> Status {
        if (!(v > 0))
            return valueError(where, key, "expected > 0, found " + Json(v).dump());
        return {};
    };
    LS_TRY(positive("sample_rate", sampleRate));
    LS_TRY(positive("win_length", winLength));
    LS_TRY(positive("hop_length", hopLength));
    LS_TRY(positive("n_fft", nFft));
    LS_TRY(positive("n_mels", nMels));
    LS_TRY(positive("frames_per_motion_frame", framesPerMotionFrame));
    LS_TRY(positive("motion_fps", motionFps));
    if (nFft % 2 != 0) {
        return valueError(where, "n_fft", "expected an even number, found " + std::to_string(nFft));
    }
    if (winLength > nFft) {
        return valueError(
            where, "win_length",
            "expected <= n_fft (" + std::to_string(nFft) + "), found " + std::to_string(winLength));
    }
    if (!(fMin >= 0.0))
        return valueError(where, "f_min", "expected >= 0, found " + Json(fMin).dump());
    if (!(fMax > fMin) || fMax > sampleRate / 2.0) {
        return valueError(where, "f_max",
                          "expected in (f_min, sample_rate / 2] = (" + Json(fMin).dump() + ", " +
                              Json(sampleRate / 2.0).dump() + "], found " + Json(fMax).dump());
    }
    if (scale != "log" && scale != "power") {
        return valueError(where, "scale", "expected \"log\" or \"power\", found \"" + scale + "\"");
    }
    if (scale == "log" && !(topDb > 0.0)) {
        return valueError(where, "top_db", "expected > 0, found " + Json(topDb).dump());
    }
    return {};
}

MelSpectrogram::MelSpectrogram(MelConfig config) : m_config(std::move(config)) {
    if (auto status = m_config.validate("MelSpectrogram"); !status.ok()) {
        throw std::invalid_argument(status.error().message);
    }
    // librosa.filters.mel(sr, n_fft, n_mels, fmin, fmax, htk=False, norm="slaney").
    const int bins = m_config.nFft / 2 + 1;
    const int nMels = m_config.nMels;
    std::vector<double> melHz(size_t(nMels) + 2);
    const double melLo = hzToMel(m_config.fMin);
    const double melHi = hzToMel(m_config.fMax);
    for (int i = 0; i < nMels + 2; ++i) {
        melHz[size_t(i)] = melToHz(melLo + (melHi - melLo) * i / double(nMels + 1));
    }
    m_filters.setZero(nMels, bins);
    for (int m = 0; m < nMels; ++m) {
        const double lower = melHz[size_t(m)];
        const double centre = melHz[size_t(m) + 1];
        const double upper = melHz[size_t(m) + 2];
        const double enorm = 2.0 / (upper - lower);
        for (int k = 0; k < bins; ++k) {
            const double f = double(k) * m_config.sampleRate / m_config.nFft;
            const double rise = (f - lower) / (centre - lower);
            const double fall = (upper - f) / (upper - centre);
            const double w = std::max(0.0, std::min(rise, fall));
            m_filters(m, k) = float(w * enorm);
        }
    }
}

Eigen::MatrixXf MelSpectrogram::compute(const AudioBuffer& audio) const {
    const MelConfig& c = m_config;
    if (audio.sampleRate != c.sampleRate && audio.sampleRate > 0) {
        return compute(resampleAudio(audio, c.sampleRate));
    }
    const int64_t n = int64_t(audio.samples.size());
    return melRows(audio.samples.data(), n, n);
}

MelSpectrogram::RowMatrix MelSpectrogram::melRows(const float* x, int64_t n, int64_t length) const {
    const MelConfig& c = m_config;
    // The signal is x[0, n) followed by silence up to `length` (>= n).
    length = std::max(length, n);
    const int64_t frames = 1 + length / c.hopLength;
    const int nFft = c.nFft;
    const int bins = nFft / 2 + 1;
    const int pad = nFft / 2;

    // Periodic Hann window of winLength, centred in nFft (librosa's pad_center).
    const int winOffset = (nFft - c.winLength) / 2;
    std::vector<float> window(static_cast<size_t>(c.winLength));
    for (int i = 0; i < c.winLength; ++i) {
        window[size_t(i)] = float(0.5 - 0.5 * std::cos(2.0 * M_PI * i / c.winLength));
    }

    std::vector<SparseBand> bands(size_t(c.nMels));
    for (int m = 0; m < c.nMels; ++m) {
        int first = bins, last = -1;
        for (int k = 0; k < bins; ++k) {
            if (m_filters(m, k) != 0.0f) {
                first = std::min(first, k);
                last = k;
            }
        }
        SparseBand& band = bands[size_t(m)];
        band.first = last < 0 ? 0 : first;
        for (int k = first; k <= last; ++k)
            band.weights.push_back(m_filters(m, k));
    }

    // Row-major (frames x nMels) so each frame writes contiguously.
    RowMatrix mel(frames, c.nMels);
    const auto sample = [x, n](int64_t i) { return i < n ? x[i] : 0.0f; };
    // Frames [t0, t1), with this thread's own FFT plan and buffers.
    const auto computeFrames = [&](int64_t t0, int64_t t1) {
        std::unique_ptr<kiss_fftr_state, KissFftrDeleter> fft(
            kiss_fftr_alloc(nFft, 0, nullptr, nullptr));
        if (!fft)
            throw std::runtime_error("kiss_fftr_alloc failed for n_fft " + std::to_string(nFft));
        std::vector<float> frame(size_t(nFft), 0.0f);
        std::vector<kiss_fft_cpx> spectrum(static_cast<size_t>(bins));
        std::vector<float> power(static_cast<size_t>(bins));
        for (int64_t t = t0; t < t1; ++t) {
            // Sample index of frame[winOffset + i] in the unpadded signal.
            const int64_t start = t * c.hopLength - pad + winOffset;
            const bool inside = start >= 0 && start + c.winLength <= n;
            for (int i = 0; i < c.winLength; ++i) {
                float s;
                if (inside) {
                    s = x[start + i];
                } else if (length == 0) {
                    s = 0.0f;
                } else {
                    s = sample(reflectIndex(start + i, length));
                }
                frame[size_t(winOffset + i)] = s * window[size_t(i)];
            }
            kiss_fftr(fft.get(), frame.data(), spectrum.data());
            for (int k = 0; k < bins; ++k) {
                const float re = spectrum[size_t(k)].r, im = spectrum[size_t(k)].i;
                power[size_t(k)] = re * re + im * im;
            }
            float* row = mel.data() + t * c.nMels;
            for (int m = 0; m < c.nMels; ++m) {
                const SparseBand& band = bands[size_t(m)];
                const float* p = power.data() + band.first;
                float acc = 0.0f;
                for (size_t k = 0; k < band.weights.size(); ++k)
                    acc += band.weights[k] * p[k];
                row[m] = acc;
            }
        }
    };
    // Frames are independent: a long input splits over two threads (the same values).
    constexpr int64_t kFramesPerThread = 20000;  // ~3 minutes at a 10 ms hop
    if (frames >= 2 * kFramesPerThread && std::thread::hardware_concurrency() > 1) {
        const int64_t half = frames / 2;
        std::exception_ptr failure;
        std::thread second([&]() {
            try {
                computeFrames(half, frames);
            } catch (...) {
                failure = std::current_exception();
            }
        });
        computeFrames(0, half);
        second.join();
        if (failure)
            std::rethrow_exception(failure);
    } else {
        computeFrames(0, frames);
    }

    if (c.scale == "log") {
        float* v = mel.data();
        const int64_t count = mel.size();
        float peak = -std::numeric_limits<float>::infinity();
        for (int64_t i = 0; i < count; ++i) {
            v[i] = 10.0f * std::log10(std::max(v[i], float(kPowerFloor)));
            peak = std::max(peak, v[i]);
        }
        const float floorDb = peak - float(c.topDb);
        for (int64_t i = 0; i < count; ++i)
            v[i] = std::max(v[i], floorDb);
    }
    return mel;
}

Eigen::MatrixXf MelSpectrogram::computeForMotion(const AudioBuffer& audio, int motionFrames) const {
    const MelConfig& c = m_config;
    const int rows = std::max(0, motionFrames) * c.framesPerMotionFrame;
    // Audio at another rate is resampled; at the model's rate it is read in place (a long
    // clip's samples are not copied).
    AudioBuffer resampled;
    const bool convert = audio.sampleRate != c.sampleRate && audio.sampleRate > 0;
    if (convert)
        resampled = resampleAudio(audio, c.sampleRate);
    const std::vector<float>& samples = convert ? resampled.samples : audio.samples;
    // Silence after audio shorter than the motion, so that every motion frame has features of
    // its own (the last row, at (rows - 1) / rate seconds, then lies within the STFT frames).
    const int64_t needed = int64_t(std::ceil(double(motionFrames) / c.motionFps * c.sampleRate));
    const int64_t n = int64_t(samples.size());
    const RowMatrix stft = melRows(samples.data(), n, std::max(n, needed));
    Eigen::MatrixXf out(rows, c.nMels);
    if (rows == 0)
        return out;
    const int64_t last = stft.rows() - 1;
    // STFT frame t is centred at t * hop / sr seconds; row r at r / (framesPerMotionFrame * fps).
    const double framesPerRow =
        double(c.sampleRate) / (c.hopLength * c.framesPerMotionFrame * c.motionFps);
    for (int r = 0; r < rows; ++r) {
        const double pos = r * framesPerRow;
        int64_t i0 = int64_t(std::floor(pos));
        double frac = pos - double(i0);
        if (i0 >= last) {
            i0 = last;
            frac = 0.0;
        }
        const int64_t i1 = std::min(i0 + 1, last);
        out.row(r) = (1.0f - float(frac)) * stft.row(i0) + float(frac) * stft.row(i1);
    }
    return out;
}

}  // namespace ls
