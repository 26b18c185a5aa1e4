#pragma once

#include <QString>

#include <cmath>

#include "core/audio/audiobuffer.h"
#include "core/motion/flamejson.h"
#include "core/session/clip.h"

namespace ls::test {

// A generated clip in `dir`: speech-like audio (bursts of a 140 Hz tone, pauses every 1.5 s)
// as `wavName` and a nodding speaker as speaker.json, `seconds` long.
inline ClipSources writeTestClip(const QString& dir, double seconds,
                                 const QString& wavName = QStringLiteral("clip.wav")) {
    AudioBuffer audio;
    const int n = int(seconds * audio.sampleRate);
    audio.samples.resize(size_t(n));
    for (int i = 0; i < n; ++i) {
        const double t = double(i) / audio.sampleRate;
        const double env = std::fmod(t, 1.5) < 1.0 ? std::pow(std::sin(M_PI * t * 4), 2) : 0;
        audio.samples[size_t(i)] = float(0.3 * env * std::sin(2 * M_PI * 140 * t));
    }
    ClipSources s;
    s.audio = (dir + "/" + wavName).toStdString();
    if (auto written = writeWav(s.audio, audio); !written.ok())
        qFatal("writeTestClip: %s", written.error().describe().c_str());
    MotionSequence motion(int(std::lround(seconds * kDefaultFps)));
    for (int t = 0; t < motion.frames(); ++t)
        motion.data()(t, kRotationOffset) = float(0.1 * std::sin(t * 0.2));
    s.speakerMotion = (dir + "/speaker.json").toStdString();
    if (auto written = writeFlameJson(s.speakerMotion, FlameSequence{motion, "{}"}); !written.ok())
        qFatal("writeTestClip: %s", written.error().describe().c_str());
    return s;
}

}  // namespace ls::test
