#include "core/synth/speechanalysis.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/audio/autocorrelation.h"

namespace ls {

namespace {

constexpr double kHop = 0.010;                // analysis hop, seconds
constexpr double kWindow = 0.040;             // analysis window (two periods of a 50 Hz voice)
constexpr double kActiveBelowLoud = 32.0;     // dB below the loud level that still counts as speech
constexpr double kMinPause = 0.25;            // seconds of quiet that make a pause
constexpr double kNoiseFloorQuantile = 0.05;  // the background's level: the quietest frames'
constexpr double kAboveNoise = 10.0;          // dB above the background that count as speech
constexpr double kVoicedCorrelation = 0.5;

double percentile(std::vector<double> v, double q) {
    if (v.empty())
        return 0.0;
    const size_t i = std::min(v.size() - 1, size_t(q * double(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + long(i), v.end());
    return v[i];
}

struct Frames {
    std::vector<double> db;  // energy, dB relative to the loud level
    std::vector<double> f0;  // Hz, 0 unvoiced
    std::vector<bool> active;
};

Frames analyseFrames(const AudioBuffer& audio) {
    const int rate = audio.sampleRate;
    const auto& x = audio.samples;
    const int hop = std::max(1, int(std::lround(kHop * rate)));
    const int win = std::max(2, int(std::lround(kWindow * rate)));
    const int count = int(x.size()) / hop;
    Frames f;
    f.db.resize(size_t(count));
    f.f0.assign(size_t(count), 0.0);
    f.active.assign(size_t(count), false);
    const int minLag = std::max(1, rate / 400), maxLag = std::max(minLag + 1, rate / 60);
    // Lags searched: the voice's range, and short of the window (at least one product).
    const int lastLag = std::min(maxLag, win / 2 * 2 - 2);
    std::vector<double> seg(static_cast<size_t>(win));
    std::vector<double> prefix(static_cast<size_t>(win) + 1);  // running sums of seg^2
    std::vector<double> corr;
    std::unique_ptr<Autocorrelator> autocorr;
    if (lastLag >= minLag)
        autocorr = std::make_unique<Autocorrelator>(win, lastLag);
    for (int i = 0; i < count; ++i) {
        const long center = long(i) * hop + hop / 2;
        double energy = 0;
        for (int j = 0; j < win; ++j) {
            const long k = center - win / 2 + j;
            seg[size_t(j)] = (k >= 0 && k < long(x.size())) ? x[size_t(k)] : 0.0;
            energy += seg[size_t(j)] * seg[size_t(j)];
            prefix[size_t(j) + 1] = energy;
        }
        f.db[size_t(i)] = 10.0 * std::log10(energy / win + 1e-12);
        if (energy <= 1e-9 || !autocorr)
            continue;
        // Normalised autocorrelation over the voice's lag range: a periodic (voiced) frame
        // correlates with itself one period later. The products come from one FFT per frame;
        // the energies of the two overlapping parts from the running sums.
        autocorr->compute(seg.data(), corr);
        double best = 0;
        int bestLag = 0;
        for (int lag = minLag; lag <= lastLag; ++lag) {
            const double e0 = prefix[size_t(win - lag)];
            const double e1 = energy - prefix[size_t(lag)];
            const double r = corr[size_t(lag)] / std::sqrt(e0 * e1 + 1e-18);
            if (r > best) {
                best = r;
                bestLag = lag;
            }
        }
        if (best > kVoicedCorrelation && bestLag > 0)
            f.f0[size_t(i)] = double(rate) / bestLag;
    }
    // Speech is what stands out of the background: at most kActiveBelowLoud below the loud
    // level, and, in a recording with audible background noise (a room, a microphone), clearly
    // above that noise's level, taken from the quietest frames. In clean audio the noise lies
    // far below and the first rule alone decides.
    const double loud = percentile(f.db, 0.95);
    const double floor = percentile(f.db, kNoiseFloorQuantile);
    const double margin = std::min(kAboveNoise, (loud - floor) / 3.0);
    const double threshold = std::max(loud - kActiveBelowLoud, floor + margin);
    for (int i = 0; i < count; ++i) {
        f.active[size_t(i)] = f.db[size_t(i)] > threshold && loud > -80.0;
        f.db[size_t(i)] -= loud;
    }
    // Close short gaps (stop consonants) and drop clicks.
    const int closeGap = int(0.15 / kHop), minRun = int(0.06 / kHop);
    for (int pass = 0; pass < 2; ++pass) {
        const bool target = pass == 0 ? false : true;
        const int limit = pass == 0 ? closeGap : minRun;
        for (int i = 0; i < count;) {
            if (f.active[size_t(i)] != target) {
                ++i;
                continue;
            }
            int j = i;
            while (j < count && f.active[size_t(j)] == target)
                ++j;
            const bool inside = i > 0 && j < count;
            if (j - i < limit && (inside || target))
                for (int k = i; k < j; ++k)
                    f.active[size_t(k)] = !target;
            i = j;
        }
    }
    return f;
}

std::vector<double> smoothed(const std::vector<double>& db, int radius) {
    std::vector<double> out(db.size());
    for (size_t i = 0; i < db.size(); ++i) {
        double sum = 0;
        int n = 0;
        for (int d = -radius; d <= radius; ++d) {
            const long k = long(i) + d;
            if (k >= 0 && k < long(db.size())) {
                sum += std::pow(10.0, db[size_t(k)] / 10.0);
                ++n;
            }
        }
        out[i] = 10.0 * std::log10(sum / n + 1e-12);
    }
    return out;
}

// Syllables of an active run [a, b) (frame indices): peaks of the smoothed energy with at
// least 3 dB of dip to the neighbouring peak, boundaries at the dips.
std::vector<AnalysedSyllable> syllablesOf(const Frames& f, const std::vector<double>& env, int a,
                                          int b) {
    std::vector<int> peaks;
    for (int i = a; i < b; ++i) {
        const double v = env[size_t(i)];
        if ((i == a || v >= env[size_t(i - 1)]) && (i == b - 1 || v > env[size_t(i + 1)]))
            peaks.push_back(i);
    }
    // Merge peaks closer than 100 ms or without a 3 dB dip between them, keeping the louder.
    std::vector<int> kept;
    for (int p : peaks) {
        if (kept.empty()) {
            kept.push_back(p);
            continue;
        }
        const int q = kept.back();
        double dip = env[size_t(q)];
        for (int k = q; k <= p; ++k)
            dip = std::min(dip, env[size_t(k)]);
        const double lower = std::min(env[size_t(p)], env[size_t(q)]);
        if ((p - q) * kHop < 0.10 || lower - dip < 3.0) {
            if (env[size_t(p)] > env[size_t(q)])
                kept.back() = p;
        } else {
            kept.push_back(p);
        }
    }
    std::vector<AnalysedSyllable> out;
    int boundary = a;
    for (size_t s = 0; s < kept.size(); ++s) {
        const int lo = boundary;
        int hi = b;
        if (s + 1 < kept.size()) {
            hi = kept[s];
            for (int k = kept[s]; k <= kept[s + 1]; ++k)
                if (env[size_t(k)] < env[size_t(hi)])
                    hi = k;
        }
        AnalysedSyllable syl;
        syl.start = lo * kHop;
        syl.end = std::max(hi, lo + 1) * kHop;
        syl.peakTime = kept[s] * kHop;
        syl.peakDb = env[size_t(kept[s])];
        int voiced = 0;
        std::vector<double> pitches;
        for (int k = lo; k < std::max(hi, lo + 1); ++k)
            if (f.f0[size_t(k)] > 0) {
                ++voiced;
                pitches.push_back(f.f0[size_t(k)]);
            }
        syl.voicedFraction = double(voiced) / std::max(1, hi - lo);
        syl.f0 = percentile(pitches, 0.5);
        out.push_back(syl);
        boundary = std::max(hi, lo + 1);
    }
    return out;
}

}  // namespace

SpeechAnalysis analyseSpeech(const AudioBuffer& audio) {
    SpeechAnalysis result;
    result.duration = audio.durationSeconds();
    const Frames f = analyseFrames(audio);
    const int count = int(f.db.size());
    const std::vector<double> env = smoothed(f.db, 3);

    // Active regions separated by quiet shorter than a pause belong to one region.
    std::vector<std::pair<int, int>> regions;
    for (int i = 0; i < count;) {
        if (!f.active[size_t(i)]) {
            ++i;
            continue;
        }
        int j = i;
        while (j < count && f.active[size_t(j)])
            ++j;
        if (!regions.empty() && (i - regions.back().second) * kHop < kMinPause)
            regions.back().second = j;
        else
            regions.push_back({i, j});
        i = j;
    }

    std::vector<double> allF0;
    for (double v : f.f0)
        if (v > 0)
            allF0.push_back(v);
    result.medianF0 = percentile(allF0, 0.5);

    double cursor = 0;
    auto addSegment = [&](const char* kind, double start, double end) {
        if (end - start <= 1e-9)
            return;
        result.segments.push_back({kind, start, end});
        if (std::string(kind) == "pause")
            result.pauses.push_back({start, end});
    };
    for (const auto& [a, b] : regions) {
        addSegment("pause", cursor, a * kHop);
        const auto syllables = syllablesOf(f, env, a, b);
        // Laughs: >= 3 consecutive short pulses, breathy (mostly unvoiced) or far above the
        // speaking pitch (laughter's F0 runs well above speech), lasting >= 0.4 s.
        const auto laughLike = [&](const AnalysedSyllable& syl) {
            const bool breathy = syl.voicedFraction < 0.3;
            const bool high = syl.f0 > 0 && result.medianF0 > 0 && syl.f0 >= 1.4 * result.medianF0;
            return (breathy || high) && syl.end - syl.start < 0.45;
        };
        size_t s = 0;
        double regionCursor = a * kHop;
        while (s < syllables.size()) {
            size_t e = s;
            while (e < syllables.size() && laughLike(syllables[e]))
                ++e;
            const bool laugh = e - s >= 3 && syllables[e - 1].end - syllables[s].start >= 0.4;
            if (!laugh) {
                result.syllables.push_back(syllables[s]);
                ++s;
                continue;
            }
            addSegment("utterance", regionCursor, syllables[s].start);
            SpeechAnalysis::Laugh l;
            l.start = syllables[s].start;
            l.end = syllables[e - 1].end;
            for (size_t k = s; k < e; ++k)
                l.pulses.push_back({syllables[k].start, syllables[k].end - syllables[k].start});
            addSegment("laugh", l.start, l.end);
            result.laughs.push_back(std::move(l));
            regionCursor = syllables[e - 1].end;
            s = e;
        }
        addSegment("utterance", regionCursor, b * kHop);
        cursor = b * kHop;
    }
    addSegment("pause", cursor, result.duration);

    // Emphasis: clearly louder than the typical syllable, or louder and higher pitched.
    std::vector<double> peaks;
    for (const auto& syl : result.syllables)
        peaks.push_back(syl.peakDb);
    const double typical = percentile(peaks, 0.5);
    for (auto& syl : result.syllables) {
        const bool louder = syl.peakDb >= typical + 3.0;
        const bool higher = syl.f0 > 0 && result.medianF0 > 0 && syl.f0 >= 1.08 * result.medianF0;
        syl.emphasis =
            syl.voicedFraction >= 0.3 && (syl.peakDb >= typical + 6.0 || (louder && higher));
    }
    return result;
}

}  // namespace ls
