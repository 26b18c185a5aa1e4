#pragma once

#include <cmath>

#include "core/audio/audiobuffer.h"

namespace ls::test {

// A pure tone of `seconds` at `rate` Hz.
inline AudioBuffer sine(double freq, double seconds, int rate = kModelSampleRate,
                        float amp = 0.5f) {
    AudioBuffer a;
    a.sampleRate = rate;
    a.samples.resize(size_t(seconds * rate));
    for (size_t i = 0; i < a.samples.size(); ++i)
        a.samples[i] = amp * float(std::sin(2.0 * M_PI * freq * double(i) / rate));
    return a;
}

// Estimated frequency from upward zero crossings.
inline double zeroCrossingHz(const AudioBuffer& a) {
    int crossings = 0;
    for (size_t i = 1; i < a.samples.size(); ++i)
        if (a.samples[i - 1] < 0.0f && a.samples[i] >= 0.0f)
            ++crossings;
    return crossings / a.durationSeconds();
}

}  // namespace ls::test
