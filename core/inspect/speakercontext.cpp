#include "core/inspect/speakercontext.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace ls {

EnergyTable computeEnergies(const L2LSplit& split, const SplitDistributions& d) {
    EnergyTable table;
    const size_t rows = d.sequence.size();
    table.energy.assign(rows, 0.0);
    if (split.audio.empty())
        return table;
    const int audioFrames = kAudioPerMotionFrame * split.frames;
    for (size_t r = 0; r < rows; ++r) {
        const int first = kAudioPerMotionFrame * kWindowFrames * d.window[r];
        const int n = kAudioPerMotionFrame * kWindowFrames;
        double sum = 0;
        for (int t = first; t < std::min(first + n, audioFrames); ++t) {
            const float* row = split.audio.data() +
                               (size_t(d.sequence[r]) * size_t(audioFrames) + size_t(t)) * kMelBins;
            for (int b = 0; b < kMelBins; ++b)
                sum += row[b];
        }
        table.energy[r] = sum / (double(n) * kMelBins);
    }
    if (!table.energy.empty()) {
        std::vector<double> sorted = table.energy;
        const size_t at = sorted.size() / 4;
        std::nth_element(sorted.begin(), sorted.begin() + long(at), sorted.end());
        table.pauseThreshold = sorted[at];
    }
    return table;
}

std::vector<SpeakerContext> topContexts(int code, int count, const L2LSplit& split,
                                        const SplitDistributions& d,
                                        const std::vector<std::vector<int>>& tokens,
                                        const EnergyTable& energies) {
    std::vector<SpeakerContext> out;
    const Eigen::Index rows = d.probability.rows();
    if (code < 0 || code >= d.probability.cols() || rows == 0)
        return out;
    std::vector<int> order(static_cast<size_t>(rows));
    std::iota(order.begin(), order.end(), 0);
    const int n = std::min<int>(count, int(rows));
    std::partial_sort(order.begin(), order.begin() + n, order.end(), [&](int a, int b) {
        const float pa = d.probability(a, code), pb = d.probability(b, code);
        return pa != pb ? pa > pb : a < b;
    });
    const int contextFrames = 5 * kWindowFrames;  // shown context: the window and 4 before it
    for (int i = 0; i < n; ++i) {
        const int r = order[size_t(i)];
        SpeakerContext c;
        c.sequence = d.sequence[size_t(r)];
        c.window = d.window[size_t(r)];
        c.probability = d.probability(r, code);
        if (size_t(c.sequence) < tokens.size() &&
            size_t(c.window) < tokens[size_t(c.sequence)].size())
            c.groundTruth = tokens[size_t(c.sequence)][size_t(c.window)];
        if (size_t(r) < energies.energy.size()) {
            c.audioEnergy = energies.energy[size_t(r)];
            c.pause = c.audioEnergy < energies.pauseThreshold;
        }
        const int last = std::min(split.frames, (c.window + 1) * kWindowFrames);
        const int first = std::max(0, last - contextFrames);
        if (last > first) {
            const MotionSequence speaker =
                split.speakerSequence(c.sequence).slice(first, last - first);
            double pmin = 1e9, pmax = -1e9, jmin = 1e9, jmax = -1e9;
            for (int t = 0; t < speaker.frames(); ++t) {
                const double p = speaker.headEuler(t).pitch, j = speaker.data()(t, kJawOffset);
                pmin = std::min(pmin, p);
                pmax = std::max(pmax, p);
                jmin = std::min(jmin, j);
                jmax = std::max(jmax, j);
            }
            c.speakerPitchRange = pmax - pmin;
            c.speakerJawRange = jmax - jmin;
        }
        out.push_back(c);
    }
    return out;
}

}  // namespace ls
