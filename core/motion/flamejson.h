#pragma once

#include <string>

#include "core/base/result.h"
#include "core/motion/motionsequence.h"

namespace ls {

inline constexpr int kFlameJsonVersion = 1;

// A FLAME parameter sequence as exchanged with other tools (docs/formats.md, "FLAME sequence
// JSON v1"). `provenanceJson` is the provenance object as JSON text ("{}" when absent): model
// id, seeds, tokens, pins, source files; kept verbatim on import.
struct FlameSequence {
    MotionSequence motion;
    std::string provenanceJson = "{}";
};

// Serialises to JSON text. Floats are written in shortest round-trip form, so
// parseFlameJson(toFlameJson(x)) reproduces every value exactly.
std::string toFlameJson(const FlameSequence& sequence);
Status writeFlameJson(const std::string& path, const FlameSequence& sequence);

// Parses and validates: format/version, fps > 0, frames, each array's width (50 / 3 / 3) and
// length (all equal to `frames`), finite values. Errors name the file and the field.
Result<FlameSequence> parseFlameJson(const std::string& text, const std::string& name);
Result<FlameSequence> readFlameJson(const std::string& path);

// Loads motion from a .npy (frames x 56 or frames x 184, or 1 x frames x 56/184) or a FLAME JSON
// file, chosen by extension.
Result<MotionSequence> readMotionFile(const std::string& path, double fps = kDefaultFps);

// A motion track that goes with `frames` frames of audio at kDefaultFps (a speaker motion, a
// ground-truth listener): read with readMotionFile, checked finite, resampled to kDefaultFps
// (tracks of a 25 or 60 fps video come at its rate), and refused (Mismatch naming the file)
// unless its duration agrees with the audio's within one second. `what` names the track in
// messages ("speaker motion").
Result<MotionSequence> readMotionTrack(const std::string& path, const std::string& what,
                                       int frames);
// The same checks on a track already read from `path` (readMotionFile), so that reading can run
// beside decoding the audio that gives `frames`.
Result<MotionSequence> fitMotionTrack(const MotionSequence& read, const std::string& path,
                                      const std::string& what, int frames);

}  // namespace ls
