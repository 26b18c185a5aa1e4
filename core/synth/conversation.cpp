#include "core/synth/conversation.h"
#include "core/synth/speechanalysis.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "core/base/rng.h"
#include "core/motion/smoothing.h"

namespace ls {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Salts of the independent random streams of one conversation.
constexpr uint64_t kStructureStream = 1;
constexpr uint64_t kVoiceStream = 2;
constexpr uint64_t kSpeakerStream = 3;
constexpr uint64_t kListenerStream = 4;
constexpr uint64_t kResponseStream = 5;

constexpr double kMaxHeadRad = 0.3;
constexpr double kMaxExpression = 2.0;

// Vowel targets (Peterson & Barney style averages of an adult voice) and how far each opens
// the jaw, so the jaw track and the formants tell the same story.
struct Vowel {
    double f1, f2, f3;
    double openness;
};
constexpr std::array<Vowel, 6> kVowels = {{
    {730, 1090, 2440, 1.0},   // a
    {530, 1840, 2480, 0.7},   // e
    {270, 2290, 3010, 0.35},  // i
    {570, 840, 2410, 0.75},   // o
    {300, 870, 2240, 0.4},    // u
    {660, 1720, 2410, 0.85},  // ae
}};
constexpr double kF4 = 3500.0;
constexpr std::array<double, 4> kBandwidths = {80.0, 100.0, 140.0, 200.0};

struct Syllable {
    double start = 0, end = 0;  // seconds
    double voicedStart = 0;     // after the fricative onset, if any
    bool unvoiced = false;
    bool emphasis = false;
    int vowel = 0;
    double f0Start = 0, f0End = 0;
    double gain = 1;
};

struct Laugh {
    double start = 0, end = 0;
    std::vector<std::pair<double, double>> pulses;  // "ha" start, duration (seconds)
};

struct Structure {
    std::vector<Syllable> syllables;
    std::vector<Laugh> laughs;
    std::vector<SpeechSegment> segments;
    std::vector<std::pair<double, double>> pauses;  // onset, end
};

double semitones(double s) {
    return std::pow(2.0, s / 12.0);
}

double smoothstep(double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3.0 - 2.0 * x);
}

// Attack / hold / release with raised-cosine edges; tau in seconds from the start.
double pulseShape(double tau, double attack, double hold, double release) {
    if (tau < 0)
        return 0;
    if (tau < attack) {
        const double s = std::sin(0.5 * kPi * tau / attack);
        return s * s;
    }
    tau -= attack;
    if (tau < hold)
        return 1;
    tau -= hold;
    if (tau < release) {
        const double c = std::cos(0.5 * kPi * tau / release);
        return c * c;
    }
    return 0;
}

// Raised-cosine bump of half-width `half` centred at 0.
double bump(double dt, double half) {
    if (std::fabs(dt) >= half)
        return 0;
    return 0.5 * (1.0 + std::cos(kPi * dt / half));
}

// Envelope of a syllable's voiced part at relative position u in [0, 1).
double syllableEnvelope(double u) {
    constexpr double kAttack = 0.25, kRelease = 0.35;
    if (u < 0 || u >= 1)
        return 0;
    if (u < kAttack)
        return 0.5 - 0.5 * std::cos(kPi * u / kAttack);
    if (u > 1 - kRelease)
        return 0.5 + 0.5 * std::cos(kPi * (u - (1 - kRelease)) / kRelease);
    return 1;
}

// Rosenberg glottal flow over one period (phase in [0, 1)): opening, closing, closed.
double glottalFlow(double phase) {
    constexpr double kOpen = 0.4, kClose = 0.16;
    if (phase < kOpen)
        return 0.5 * (1.0 - std::cos(kPi * phase / kOpen));
    if (phase < kOpen + kClose)
        return std::cos(0.5 * kPi * (phase - kOpen) / kClose);
    return 0;
}

// A second-order IIR resonator (Klatt's form) with unity gain at DC, so a cascade of them
// shapes the spectrum like a vocal tract without changing the overall level much.
struct Resonator {
    double a = 1, b = 0, c = 0;
    double y1 = 0, y2 = 0;

    void set(double freq, double bandwidth, double sampleRate) {
        const double r = std::exp(-kPi * bandwidth / sampleRate);
        c = -r * r;
        b = 2.0 * r * std::cos(2.0 * kPi * freq / sampleRate);
        a = 1.0 - b - c;
    }
    double process(double x) {
        const double y = a * x + b * y1 + c * y2;
        y2 = y1;
        y1 = y;
        return y;
    }
};

int toFrame(double seconds, double fps) {
    return static_cast<int>(std::lround(seconds * fps));
}

// Normalises `buffer` to the given RMS (over its first `count` samples) and adds it into
// `out` at `offset`.
void mixNormalised(const std::vector<double>& buffer, size_t count, double targetRms, long offset,
                   std::vector<double>& out) {
    double energy = 0;
    for (size_t i = 0; i < count && i < buffer.size(); ++i)
        energy += buffer[i] * buffer[i];
    if (count == 0 || energy <= 0)
        return;
    const double scale = targetRms / std::sqrt(energy / double(count));
    for (size_t i = 0; i < buffer.size(); ++i) {
        const long n = offset + long(i);
        if (n >= 0 && n < long(out.size()))
            out[size_t(n)] += scale * buffer[i];
    }
}

// --- speech structure -----------------------------------------------------------------------

Structure buildStructure(const SynthConfig& config, double duration, Rng& rng) {
    const SpeechParams& sp = config.speech;
    const VoiceParams& vp = config.voice;
    Structure st;
    double t = std::min(sp.leadInSeconds, duration);
    if (t > 0)
        st.segments.push_back({"pause", 0.0, t});
    while (t < duration - 0.1) {
        const double uttStart = t;
        const double uttEnd =
            std::min(t + rng.uniform(sp.utteranceMinSeconds, sp.utteranceMaxSeconds), duration);
        const double baseF0 = vp.pitchMeanHz * semitones(vp.pitchJitterSemitones * rng.normal());
        const size_t first = st.syllables.size();
        double s = uttStart;
        while (true) {
            const double d =
                (1.0 / sp.syllableRateHz) * (1.0 + sp.syllableRateJitter * rng.uniform(-1.0, 1.0));
            if (s + d > uttEnd)
                break;
            Syllable syl;
            syl.start = s;
            syl.end = s + d;
            syl.vowel = int(rng.uniformInt(0, int64_t(kVowels.size()) - 1));
            syl.unvoiced = rng.bernoulli(vp.unvoicedProbability);
            syl.voicedStart = syl.unvoiced ? s + 0.7 * d * rng.uniform(0.2, 0.35) : s;
            syl.emphasis = rng.bernoulli(sp.emphasisProbability);
            const double progress =
                (0.5 * (syl.start + syl.end) - uttStart) / std::max(uttEnd - uttStart, 1e-6);
            const double offset = vp.declinationSemitones * (0.5 - progress) + 0.7 * rng.normal() +
                                  (syl.emphasis ? vp.emphasisPitchSemitones : 0.0);
            syl.f0Start = std::clamp(baseF0 * semitones(offset + 0.3), 40.0, 600.0);
            syl.f0End = std::clamp(baseF0 * semitones(offset - 0.5), 40.0, 600.0);
            syl.gain = (syl.emphasis ? vp.emphasisGain : 1.0) * rng.uniform(0.8, 1.15);
            st.syllables.push_back(syl);
            s += d;
        }
        if (st.syllables.size() == first)
            break;  // not even one syllable fits before the end of the conversation
        double end = st.syllables.back().end;
        st.segments.push_back({"utterance", uttStart, end});
        const bool laughs = rng.bernoulli(sp.laughProbability);
        const double laughLength = rng.uniform(sp.laughMinSeconds, sp.laughMaxSeconds);
        // A laugh cut off by the end of the conversation would be a cue without its sound.
        if (laughs && end + laughLength <= duration) {
            Laugh laugh;
            laugh.start = end;
            laugh.end = end + laughLength;
            const double rate = rng.uniform(4.0, 5.5);  // "ha" pulses per second
            for (double p = laugh.start; p + 0.6 / rate <= laugh.end; p += 1.0 / rate)
                laugh.pulses.push_back({p, 0.6 / rate * rng.uniform(0.85, 1.15)});
            st.segments.push_back({"laugh", laugh.start, laugh.end});
            end = laugh.end;
            st.laughs.push_back(std::move(laugh));
        }
        if (end >= duration)
            break;
        const double pauseEnd =
            std::min(end + rng.uniform(sp.pauseMinSeconds, sp.pauseMaxSeconds), duration);
        st.pauses.push_back({end, pauseEnd});
        st.segments.push_back({"pause", end, pauseEnd});
        t = pauseEnd;
    }
    const double covered = st.segments.empty() ? 0.0 : st.segments.back().end;
    if (covered < duration)
        st.segments.push_back({"pause", covered, duration});
    return st;
}

double emphasisTime(const Syllable& s) {
    return s.voicedStart + 0.4 * (s.end - s.voicedStart);
}

// --- audio ----------------------------------------------------------------------------------

void synthVoiced(const Syllable& syl, const SynthConfig& config, Rng& rng,
                 std::vector<double>& out) {
    const double sr = config.sampleRate;
    const Vowel& v = kVowels[size_t(syl.vowel)];
    const long n0 = std::lround(syl.voicedStart * sr);
    const long count = std::lround(syl.end * sr) - n0;
    if (count <= 0)
        return;
    const long tail = std::lround(0.02 * sr);  // let the resonators ring out
    std::vector<double> buf(size_t(count + tail), 0.0);
    std::array<Resonator, 4> tract;
    double phase = rng.uniform();
    double prevFlow = glottalFlow(phase);
    for (long i = 0; i < count + tail; ++i) {
        const double u = double(i) / double(count);
        if (i % 16 == 0) {
            // Formants glide from a consonant locus into the vowel over the first 30%.
            const double w = smoothstep(u / 0.3);
            const double f1 = 0.55 * v.f1 + (v.f1 - 0.55 * v.f1) * w;
            const double f2 = 1700.0 + (v.f2 - 1700.0) * w;
            const std::array<double, 4> f = {f1, f2, v.f3, kF4};
            for (size_t k = 0; k < 4; ++k)
                tract[k].set(f[k], kBandwidths[k], sr);
        }
        double x = 0;
        if (i < count) {
            const double f0 = syl.f0Start + (syl.f0End - syl.f0Start) * u;
            phase += f0 / sr;
            if (phase >= 1.0)
                phase -= 1.0;
            const double flow = glottalFlow(phase);
            // Radiated flow derivative, scaled per period so its level does not depend on f0.
            double src = (flow - prevFlow) * sr / f0;
            prevFlow = flow;
            src += config.voice.breathiness * rng.normal() * (0.5 + flow);
            x = src * syllableEnvelope(u);
        }
        for (Resonator& r : tract)
            x = r.process(x);
        buf[size_t(i)] = x;
    }
    mixNormalised(buf, size_t(count), config.voice.amplitude * syl.gain, n0, out);
}

void synthFricative(const Syllable& syl, const SynthConfig& config, Rng& rng,
                    std::vector<double>& out) {
    const double sr = config.sampleRate;
    const long n0 = std::lround(syl.start * sr);
    // The fricative ends a little after voicing starts (voicedStart sits at 70% of it).
    const long count = std::lround((syl.voicedStart - syl.start) / 0.7 * sr);
    if (count <= 0)
        return;
    Resonator hiss;
    hiss.set(rng.uniform(3000.0, 6000.0), rng.uniform(1200.0, 2500.0), sr);
    std::vector<double> buf(size_t(count), 0.0);
    double prev = 0;
    for (long i = 0; i < count; ++i) {
        const double w = rng.normal();
        const double hp = w - prev;  // first difference: white noise tilted up
        prev = w;
        const double u = double(i) / double(count);
        buf[size_t(i)] = hiss.process(hp) * std::sin(kPi * u);
    }
    mixNormalised(buf, size_t(count), config.voice.amplitude * config.voice.unvoicedGain * syl.gain,
                  n0, out);
}

void synthLaugh(const Laugh& laugh, const SynthConfig& config, Rng& rng, std::vector<double>& out) {
    const double sr = config.sampleRate;
    const Vowel& v = kVowels[0];
    const size_t n = laugh.pulses.size();
    for (size_t k = 0; k < n; ++k) {
        const auto [start, duration] = laugh.pulses[k];
        const long n0 = std::lround(start * sr);
        const long count = std::lround(duration * sr);
        const long tail = std::lround(0.02 * sr);
        std::array<Resonator, 4> tract;
        const std::array<double, 4> f = {v.f1, v.f2, v.f3, kF4};
        for (size_t i = 0; i < 4; ++i)
            tract[i].set(f[i], 2.0 * kBandwidths[i], sr);  // breathy: broad formants
        const double decay = 1.0 - 0.4 * double(k) / double(std::max<size_t>(n, 1));
        const double f0 = config.voice.pitchMeanHz * 1.7 * (1.0 - 0.15 * double(k) / double(n));
        double phase = rng.uniform();
        double prevFlow = glottalFlow(phase);
        std::vector<double> buf(size_t(count + tail), 0.0);
        for (long i = 0; i < count + tail; ++i) {
            double x = 0;
            if (i < count) {
                const double u = double(i) / double(count);
                phase += f0 / sr;
                if (phase >= 1.0)
                    phase -= 1.0;
                const double flow = glottalFlow(phase);
                const double voiced = (flow - prevFlow) * sr / f0;
                prevFlow = flow;
                // Mostly aspiration with a little voicing: laughter's breathy "h" bursts.
                const double src = 0.5 * voiced + 1.5 * rng.normal() * (0.3 + flow);
                const double env =
                    u < 0.15 ? std::pow(std::sin(kPi * u / 0.3), 2.0) : std::exp(-4.0 * (u - 0.15));
                x = src * env;
            }
            for (Resonator& r : tract)
                x = r.process(x);
            buf[size_t(i)] = x;
        }
        mixNormalised(buf, size_t(count), config.voice.amplitude * config.voice.laughGain * decay,
                      n0, out);
    }
}

AudioBuffer synthAudio(const Structure& st, const SynthConfig& config, int samples, Rng& rng) {
    std::vector<double> out(size_t(samples), 0.0);
    for (const Syllable& syl : st.syllables) {
        if (syl.unvoiced)
            synthFricative(syl, config, rng, out);
        synthVoiced(syl, config, rng, out);
    }
    for (const Laugh& laugh : st.laughs)
        synthLaugh(laugh, config, rng, out);
    AudioBuffer audio;
    audio.sampleRate = config.sampleRate;
    audio.samples.resize(out.size());
    for (size_t i = 0; i < out.size(); ++i) {
        const double x = out[i] + config.voice.noiseFloor * rng.normal();
        audio.samples[i] = float(std::clamp(x, -0.99, 0.99));
    }
    return audio;
}

// --- motion ---------------------------------------------------------------------------------

// Frame-rate motion channels in double precision before packing into the 56 columns.
struct Channels {
    explicit Channels(int frames)
        : expression(size_t(frames), std::array<double, kExpressionDims>{}),
          pitch(size_t(frames), 0.0),
          yaw(size_t(frames), 0.0),
          roll(size_t(frames), 0.0),
          jaw(size_t(frames), 0.0) {}
    int frames() const { return int(pitch.size()); }

    std::vector<std::array<double, kExpressionDims>> expression;
    std::vector<double> pitch, yaw, roll, jaw;  // radians; jaw = opening about x
};

// Slow AR(1) noise with the given std and correlation time (seconds).
void addSlowNoise(std::vector<double>& out, double stddev, double tau, double fps, Rng& rng) {
    if (stddev <= 0)
        return;
    const double a = std::exp(-1.0 / (tau * fps));
    const double innovation = std::sqrt(1.0 - a * a) * stddev;
    double x = stddev * rng.normal();
    for (double& v : out) {
        v += x;
        x = a * x + innovation * rng.normal();
    }
}

void addExpressionNoise(Channels& ch, int component, double stddev, double tau, double fps,
                        Rng& rng) {
    std::vector<double> noise(size_t(ch.frames()), 0.0);
    addSlowNoise(noise, stddev, tau, fps, rng);
    for (int f = 0; f < ch.frames(); ++f)
        ch.expression[size_t(f)][size_t(component)] += noise[size_t(f)];
}

// Two slow sinusoids per axis with random periods and phases.
void addSway(Channels& ch, double amplitude, double fps, Rng& rng) {
    std::vector<double>* axes[3] = {&ch.pitch, &ch.yaw, &ch.roll};
    const double axisScale[3] = {1.0, 1.0, 0.5};
    for (int a = 0; a < 3; ++a) {
        const double p1 = rng.uniform(4.0, 9.0), p2 = rng.uniform(2.0, 4.0);
        const double ph1 = rng.uniform(0.0, 2 * kPi), ph2 = rng.uniform(0.0, 2 * kPi);
        for (int f = 0; f < ch.frames(); ++f) {
            const double t = f / fps;
            (*axes[a])[size_t(f)] +=
                amplitude * axisScale[a] *
                (0.7 * std::sin(2 * kPi * t / p1 + ph1) + 0.3 * std::sin(2 * kPi * t / p2 + ph2));
        }
    }
}

// Blinks as a Poisson process (with a short refractory time): fast close, slower open.
void addBlinks(Channels& ch, double rate, double amplitude, double fps, Rng& rng) {
    if (rate <= 0 || amplitude <= 0)
        return;
    const double duration = ch.frames() / fps;
    double t = -std::log(1.0 - rng.uniform()) / rate;
    while (t < duration) {
        constexpr double kClose = 0.08, kOpen = 0.17;
        const int f0 = std::max(0, int(std::floor(t * fps)));
        const int f1 = std::min(ch.frames(), int(std::ceil((t + kClose + kOpen) * fps)) + 1);
        for (int f = f0; f < f1; ++f) {
            const double dt = f / fps - t;
            double v = 0;
            if (dt >= 0 && dt < kClose)
                v = std::sin(0.5 * kPi * dt / kClose);
            else if (dt >= kClose && dt < kClose + kOpen)
                v = std::cos(0.5 * kPi * (dt - kClose) / kOpen);
            ch.expression[size_t(f)][kSynthBlink] += amplitude * v;
        }
        t += std::max(0.4, -std::log(1.0 - rng.uniform()) / rate);
    }
}

MotionSequence packChannels(const Channels& ch, double fps) {
    MotionSequence motion(ch.frames(), fps);
    MotionMatrix& m = motion.data();
    for (int f = 0; f < ch.frames(); ++f) {
        const size_t i = size_t(f);
        for (int k = 0; k < kExpressionDims; ++k)
            m(f, k) =
                float(std::clamp(ch.expression[i][size_t(k)], -kMaxExpression, kMaxExpression));
        EulerAngles e;
        e.pitch = std::clamp(ch.pitch[i], -kMaxHeadRad, kMaxHeadRad);
        e.yaw = std::clamp(ch.yaw[i], -kMaxHeadRad, kMaxHeadRad);
        e.roll = std::clamp(ch.roll[i], -kMaxHeadRad, kMaxHeadRad);
        m.block<1, 3>(f, kRotationOffset) = eulerToAxisAngle(e).transpose();
        // A pure rotation about x is its own axis-angle: (angle, 0, 0).
        m(f, kJawOffset) = float(std::clamp(ch.jaw[i], 0.0, 0.3));
        m(f, kJawOffset + 1) = 0.0f;
        m(f, kJawOffset + 2) = 0.0f;
    }
    return motion;
}

MotionSequence speakerMotion(const Structure& st, const SynthConfig& config, int frames, Rng& rng) {
    const SpeakerMotionParams& p = config.speakerMotion;
    const double fps = config.fps;
    Channels ch(frames);

    // Mouth opening per frame: the envelope of the syllable being spoken times its vowel's
    // openness, a little wider on emphasis.
    std::vector<double> mouth(size_t(frames), 0.0);
    for (const Syllable& syl : st.syllables) {
        const int f0 = std::max(0, int(std::floor(syl.voicedStart * fps)));
        const int f1 = std::min(frames, int(std::ceil(syl.end * fps)) + 1);
        const double open = kVowels[size_t(syl.vowel)].openness * (syl.emphasis ? 1.2 : 1.0);
        for (int f = f0; f < f1; ++f) {
            const double u = (f / fps - syl.voicedStart) / (syl.end - syl.voicedStart);
            mouth[size_t(f)] = std::max(mouth[size_t(f)], open * syllableEnvelope(u));
        }
    }
    // Laughter: the jaw opens on each "ha", the smile ramps up and lingers, the head tips back.
    std::vector<double> laughJaw(size_t(frames), 0.0), laughRamp(size_t(frames), 0.0);
    for (const Laugh& laugh : st.laughs) {
        for (const auto& [start, duration] : laugh.pulses) {
            const int f0 = std::max(0, int(std::floor(start * fps)));
            const int f1 = std::min(frames, int(std::ceil((start + duration) * fps)) + 1);
            for (int f = f0; f < f1; ++f) {
                const double u = (f / fps - start) / duration;
                const double v = u < 0 || u >= 1 ? 0.0 : std::sin(kPi * std::sqrt(u));
                laughJaw[size_t(f)] = std::max(laughJaw[size_t(f)], v);
            }
        }
        const double hold = std::max(0.0, laugh.end - laugh.start - 0.25);
        const int f0 = std::max(0, int(std::floor(laugh.start * fps)));
        const int f1 = std::min(frames, int(std::ceil((laugh.end + 0.6) * fps)) + 1);
        for (int f = f0; f < f1; ++f) {
            const double v = pulseShape(f / fps - laugh.start, 0.25, hold, 0.6);
            laughRamp[size_t(f)] = std::max(laughRamp[size_t(f)], v);
        }
    }

    // Components 5.. follow the mouth with speaker-specific weights: real expression
    // components all move a little with speech.
    std::array<double, kExpressionDims> speechWeight{};
    for (int k = 5; k < 15; ++k)
        speechWeight[size_t(k)] = 0.25 * rng.normal();

    double smoothMouth = 0;
    const double mouthSmoothing = std::exp(-1.0 / (0.15 * fps));
    for (int f = 0; f < frames; ++f) {
        const size_t i = size_t(f);
        const double t = f / fps;
        auto& e = ch.expression[i];
        e[kSynthMouthOpen] += p.mouthOpenExpression * std::max(mouth[i], 0.8 * laughJaw[i]);
        e[kSynthSmile] += 0.1 + p.laughSmile * laughRamp[i];
        for (int k = 5; k < 15; ++k)
            e[size_t(k)] += speechWeight[size_t(k)] * mouth[i];
        ch.jaw[i] = 0.005 + p.jawOpenRad * mouth[i] + p.laughJawRad * laughJaw[i];
        smoothMouth = mouthSmoothing * smoothMouth + (1.0 - mouthSmoothing) * mouth[i];
        ch.pitch[i] += p.talkingHeadRad * smoothMouth;
        ch.pitch[i] += laughRamp[i] * (-0.05 + 0.015 * std::sin(2 * kPi * 4.5 * t));
    }
    for (const Syllable& syl : st.syllables) {
        if (!syl.emphasis)
            continue;
        const double te = emphasisTime(syl);
        const int f0 = std::max(0, int(std::floor((te - 0.35) * fps)));
        const int f1 = std::min(frames, int(std::ceil((te + 0.35) * fps)) + 1);
        for (int f = f0; f < f1; ++f) {
            const double dt = f / fps - te;
            ch.expression[size_t(f)][kSynthBrowRaise] += p.emphasisBrow * bump(dt, 0.3);
            ch.pitch[size_t(f)] += p.emphasisNodRad * bump(dt - 0.05, 0.2);
        }
    }
    for (const auto& pause : st.pauses) {
        if (!rng.bernoulli(p.lipPressProbability))
            continue;
        const double tp = pause.first + 0.15;
        const int f0 = std::max(0, int(std::floor((tp - 0.2) * fps)));
        const int f1 = std::min(frames, int(std::ceil((tp + 0.2) * fps)) + 1);
        for (int f = f0; f < f1; ++f)
            ch.expression[size_t(f)][kSynthLipPress] += p.lipPress * bump(f / fps - tp, 0.2);
    }
    addBlinks(ch, p.blinkRateHz, p.blinkAmplitude, fps, rng);
    addSway(ch, p.swayRad, fps, rng);
    for (int k = 0; k < kExpressionDims; ++k) {
        const double sd = k < 5 ? 0.02 : p.expressionNoise / (1.0 + 0.05 * (k - 5));
        addExpressionNoise(ch, k, sd, 0.6, fps, rng);
    }
    addExpressionNoise(ch, kSynthSmile, 0.1, 2.0, fps, rng);
    return packChannels(ch, fps);
}

// --- listener policy ------------------------------------------------------------------------

struct ResponseDraw {
    double uMode, uAlt, uKind;
    int lag;
    int nodCycles;
    double nodFrequency;
    double amplitudeFactor;
};

// Every policy cue draws the same values in the same order from its own stream, so changing a
// probability only flips choices and never shifts the randomness of later events.
ResponseDraw drawResponse(const ListenerStyle& style, Rng& rng) {
    ResponseDraw d;
    d.uMode = rng.uniform();
    d.uAlt = rng.uniform();
    d.uKind = rng.uniform();
    // Clamping (rather than rejecting) at 3 std keeps the distribution symmetric, so the mean
    // lag stays the configured one.
    const double z = std::clamp(rng.normal(), -3.0, 3.0);
    d.lag = std::max(0, int(std::lround(style.lagMeanFrames + style.lagJitterFrames * z)));
    d.nodCycles = int(rng.uniformInt(style.nodCyclesMin, style.nodCyclesMax));
    d.nodFrequency = rng.uniform(style.nodFreqMinHz, style.nodFreqMaxHz);
    const double za = std::clamp(rng.normal(), -2.5, 2.5);
    d.amplitudeFactor = std::max(0.1, 1.0 + style.amplitudeJitter * za);
    return d;
}

void addPulse(Channels& ch, int component, int startFrame, double amplitude, double attack,
              double hold, double release, double fps) {
    const int f1 =
        std::min(ch.frames(), startFrame + int(std::ceil((attack + hold + release) * fps)) + 1);
    for (int f = std::max(0, startFrame); f < f1; ++f)
        ch.expression[size_t(f)][size_t(component)] +=
            amplitude * pulseShape((f - startFrame) / fps, attack, hold, release);
}

// Head pitch down-and-up, `cycles` times at `freq` Hz, each cycle a little smaller.
void addNod(Channels& ch, int startFrame, int cycles, double freq, double amplitude, double fps) {
    const int length = int(std::lround(cycles / freq * fps));
    for (int f = std::max(0, startFrame); f < std::min(ch.frames(), startFrame + length); ++f) {
        const double tau = (f - startFrame) / fps;
        const int cycle = std::min(cycles - 1, int(tau * freq));
        const double s = std::sin(kPi * freq * tau);
        ch.pitch[size_t(f)] += amplitude * (1.0 - 0.25 * cycle) * s * s;
    }
}

void applyListenerPolicy(std::vector<SynthEvent>& events, const SynthConfig& config, uint64_t seed,
                         Channels& ch) {
    const ListenerStyle& style = config.listener;
    const double fps = config.fps;
    int ordinal[2] = {0, 0};
    for (SynthEvent& ev : events) {
        const bool pause = ev.type == "pause_onset";
        const bool laugh = ev.type == "laugh";
        if (!pause && !laugh)
            continue;
        const uint64_t salt = (uint64_t(laugh ? 2 : 1) << 32) | uint64_t(ordinal[laugh]++);
        Rng rng(mixSeed(mixSeed(seed, kResponseStream), salt));
        const ResponseDraw d = drawResponse(style, rng);
        if (pause) {
            if (d.uMode < style.pNod)
                ev.response = "nod";
            else if (d.uAlt < style.pAlt)
                ev.response = d.uKind < style.altBrowFraction ? "brow_raise" : "smile";
            else
                ev.response = "none";
        } else {
            ev.response = d.uMode < style.pSmile ? "mirror_smile" : "none";
        }
        if (ev.response == "none")
            continue;
        ev.lagFrames = d.lag;
        ev.responseFrame = ev.frame + d.lag;
        if (ev.response == "nod") {
            ev.nodCycles = d.nodCycles;
            ev.nodFrequencyHz = d.nodFrequency;
            ev.amplitude = style.nodAmplitudeRad * d.amplitudeFactor;
            addNod(ch, ev.responseFrame, ev.nodCycles, ev.nodFrequencyHz, ev.amplitude, fps);
            ev.responseEndFrame =
                ev.responseFrame + int(std::lround(ev.nodCycles / ev.nodFrequencyHz * fps));
        } else if (ev.response == "brow_raise") {
            ev.amplitude = style.browAmplitude * d.amplitudeFactor;
            addPulse(ch, kSynthBrowRaise, ev.responseFrame, ev.amplitude, 0.15, 0.35, 0.45, fps);
            ev.responseEndFrame = ev.responseFrame + int(std::lround(0.95 * fps));
        } else if (ev.response == "smile") {
            ev.amplitude = style.altSmileAmplitude * d.amplitudeFactor;
            addPulse(ch, kSynthSmile, ev.responseFrame, ev.amplitude, 0.3, 0.6, 0.6, fps);
            ev.responseEndFrame = ev.responseFrame + int(std::lround(1.5 * fps));
        } else {  // mirror_smile: held through the laughter and smileHoldSeconds beyond it
            ev.amplitude = style.mirrorSmileAmplitude * d.amplitudeFactor;
            const double hold =
                std::max(0.0, (ev.endFrame - ev.frame) / fps + style.smileHoldSeconds - 0.3);
            addPulse(ch, kSynthSmile, ev.responseFrame, ev.amplitude, 0.3, hold, 0.8, fps);
            ev.responseEndFrame = ev.responseFrame + int(std::lround((1.1 + hold) * fps));
        }
    }
}

MotionSequence listenerMotion(std::vector<SynthEvent>& events, const SynthConfig& config,
                              int frames, uint64_t seed, Rng& rng) {
    const ListenerStyle& style = config.listener;
    const double fps = config.fps;
    Channels ch(frames);

    addBlinks(ch, style.blinkRateHz, style.blinkAmplitude, fps, rng);
    addSway(ch, style.swayRad, fps, rng);
    // Posture shifts: the head settles into a new resting offset over about a second.
    if (style.postureShiftRateHz > 0) {
        const double duration = frames / fps;
        double from[3] = {0, 0, 0};
        double t = -std::log(1.0 - rng.uniform()) / style.postureShiftRateHz;
        std::vector<double>* axes[3] = {&ch.pitch, &ch.yaw, &ch.roll};
        std::vector<double> offset[3];
        for (auto& o : offset)
            o.assign(size_t(frames), 0.0);
        while (t < duration) {
            double to[3];
            for (int a = 0; a < 3; ++a)
                to[a] = std::clamp(rng.normal(), -2.0, 2.0) * style.postureShiftRad *
                        (a == 2 ? 0.5 : 1.0);
            const double move = rng.uniform(0.6, 1.2);
            const int f0 = std::min(frames, std::max(0, int(std::floor(t * fps))));
            // Frames before f0 keep the previous shift, which has settled by then.
            for (int f = f0; f < frames; ++f) {
                const double w = smoothstep((f / fps - t) / move);
                for (int a = 0; a < 3; ++a)
                    offset[a][size_t(f)] = from[a] + (to[a] - from[a]) * w;
            }
            for (int a = 0; a < 3; ++a)
                from[a] = to[a];
            t += move + -std::log(1.0 - rng.uniform()) / style.postureShiftRateHz;
        }
        for (int a = 0; a < 3; ++a)
            for (int f = 0; f < frames; ++f)
                (*axes[a])[size_t(f)] += offset[a][size_t(f)];
    }
    std::fill(ch.jaw.begin(), ch.jaw.end(), style.jawRestRad);
    addSlowNoise(ch.jaw, style.jawNoiseRad, 1.0, fps, rng);
    for (int k = 0; k < kExpressionDims; ++k) {
        const double sd = k < 5 ? 0.02 : style.expressionNoise / (1.0 + 0.05 * (k - 5));
        addExpressionNoise(ch, k, sd, 0.8, fps, rng);
    }
    for (int f = 0; f < frames; ++f)
        ch.expression[size_t(f)][kSynthSmile] += 0.05;

    applyListenerPolicy(events, config, seed, ch);
    return packChannels(ch, fps);
}

std::vector<SynthEvent> plantCues(const Structure& st, int frames, double fps) {
    std::vector<SynthEvent> events;
    auto add = [&](const char* type, double start, double end) {
        SynthEvent ev;
        ev.type = type;
        ev.frame = toFrame(start, fps);
        ev.endFrame = std::min(frames, toFrame(end, fps));
        if (ev.frame < frames)
            events.push_back(ev);
    };
    for (const auto& pause : st.pauses)
        add("pause_onset", pause.first, pause.second);
    for (const Laugh& laugh : st.laughs)
        add("laugh", laugh.start, laugh.end);
    for (const Syllable& syl : st.syllables)
        if (syl.emphasis)
            add("emphasis", emphasisTime(syl), emphasisTime(syl));
    // Ties (a laugh ends where its pause starts) keep the type order above: stable sort.
    std::stable_sort(events.begin(), events.end(),
                     [](const SynthEvent& a, const SynthEvent& b) { return a.frame < b.frame; });
    return events;
}

// The speaker's motion, the planted cues and the listener's response for a speech structure
// and its audio. The speaker and listener draw from their own streams of `seed`.
Conversation assembleConversation(const Structure& st, AudioBuffer speakerAudio,
                                  const SynthConfig& config, int frames, uint64_t seed) {
    Rng speakerRng(mixSeed(seed, kSpeakerStream));
    Rng listenerRng(mixSeed(seed, kListenerStream));
    Conversation conv;
    conv.seed = seed;
    conv.segments = st.segments;
    conv.speakerAudio = std::move(speakerAudio);
    conv.speaker = speakerMotion(st, config, frames, speakerRng);
    conv.events = plantCues(st, frames, config.fps);
    conv.listener = listenerMotion(conv.events, config, frames, seed, listenerRng);
    if (config.smoothMotion) {
        conv.speaker = bilateralSmooth(conv.speaker);
        conv.listener = bilateralSmooth(conv.listener);
    }
    return conv;
}

}  // namespace

Json SynthEvent::toJson() const {
    Json j = {{"type", type},
              {"frame", frame},
              {"end_frame", endFrame},
              {"response", response},
              {"response_frame", responseFrame},
              {"response_end_frame", responseEndFrame},
              {"lag_frames", lagFrames},
              {"amplitude", amplitude}};
    if (response == "nod") {
        j["nod_cycles"] = nodCycles;
        j["nod_frequency_hz"] = nodFrequencyHz;
    }
    return j;
}

MotionSequence redrawListener(const std::vector<SynthEvent>& events, const SynthConfig& config,
                              int frames, uint64_t seed, std::vector<SynthEvent>* responses) {
    if (Status s = config.validate("synth config"); !s.ok())
        throw std::invalid_argument(s.error().describe());
    if (frames < 1)
        throw std::invalid_argument("redrawListener: frames must be at least 1");
    std::vector<SynthEvent> cues;
    cues.reserve(events.size());
    for (const SynthEvent& e : events) {
        SynthEvent cue;
        cue.type = e.type;
        cue.frame = e.frame;
        cue.endFrame = e.endFrame;
        cues.push_back(std::move(cue));
    }
    Rng listenerRng(mixSeed(seed, kListenerStream));
    MotionSequence listener = listenerMotion(cues, config, frames, seed, listenerRng);
    if (config.smoothMotion)
        listener = bilateralSmooth(listener);
    if (responses)
        *responses = std::move(cues);
    return listener;
}

Conversation generateConversation(const SynthConfig& config, uint64_t seed) {
    if (Status s = config.validate("synth config"); !s.ok())
        throw std::invalid_argument(s.error().describe());
    const int frames = config.conversationFrames();
    const double duration = frames / config.fps;

    Rng structureRng(mixSeed(seed, kStructureStream));
    Rng voiceRng(mixSeed(seed, kVoiceStream));
    const Structure st = buildStructure(config, duration, structureRng);
    return assembleConversation(st, synthAudio(st, config, config.conversationSamples(), voiceRng),
                                config, frames, seed);
}

namespace {

// The analysed recording in the generator's own terms. Vowel openness follows loudness (a
// louder syllable opens the jaw wider), so the speaker's jaw tells the same story as the audio.
Structure structureFromSpeech(const SpeechAnalysis& a) {
    Structure st;
    st.segments = a.segments;
    st.pauses = a.pauses;
    for (const AnalysedSyllable& s : a.syllables) {
        Syllable syl;
        syl.start = s.start;
        syl.end = std::max(s.end, s.start + 0.02);
        syl.voicedStart = syl.start;
        syl.unvoiced = s.voicedFraction < 0.3;
        syl.emphasis = s.emphasis;
        const double openness = std::clamp(1.0 + s.peakDb / 20.0, 0.3, 1.0);
        size_t best = 0;
        for (size_t v = 1; v < kVowels.size(); ++v)
            if (std::abs(kVowels[v].openness - openness) <
                std::abs(kVowels[best].openness - openness))
                best = v;
        syl.vowel = int(best);
        syl.f0Start = syl.f0End = s.f0 > 0 ? s.f0 : a.medianF0;
        syl.gain = std::pow(10.0, s.peakDb / 20.0);
        st.syllables.push_back(syl);
    }
    for (const auto& l : a.laughs) {
        Laugh laugh;
        laugh.start = l.start;
        laugh.end = l.end;
        laugh.pulses = l.pulses;
        st.laughs.push_back(std::move(laugh));
    }
    return st;
}

}  // namespace

Conversation conversationFromSpeech(const SynthConfig& config, const AudioBuffer& speech,
                                    uint64_t seed) {
    if (Status s = config.validate("synth config"); !s.ok())
        throw std::invalid_argument(s.error().describe());
    const AudioBuffer audio =
        speech.sampleRate == config.sampleRate ? speech : resampleAudio(speech, config.sampleRate);
    const int frames = std::max(1, int(std::lround(audio.durationSeconds() * config.fps)));
    const size_t samples = size_t(std::llround(frames * double(config.sampleRate) / config.fps));

    AudioBuffer speakerAudio = audio;
    speakerAudio.samples.resize(samples, 0.0f);
    return assembleConversation(structureFromSpeech(analyseSpeech(audio)), std::move(speakerAudio),
                                config, frames, seed);
}

}  // namespace ls
