#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/base/result.h"
#include "core/motion/motionsequence.h"

namespace ls {

inline constexpr int kL2LFrames = 64;  // T: frames per released sequence

// One split (train or test) of one listener channel, paired listener-wise: row i of
// `listener` responds to row i of `speaker` / `audio`. Motion keeps only the 56 used columns.
struct L2LSplit {
    int count = 0;                   // N sequences
    int frames = kL2LFrames;         // T
    std::vector<float> listener;     // N x T x 56
    std::vector<float> speaker;      // N x T x 56
    std::vector<float> audio;        // N x 4T x 128 (speaker mel features)
    std::vector<std::string> files;  // N x T x 3 bookkeeping strings, or empty

    // Sequence i as MotionSequence (30 fps).
    MotionSequence listenerSequence(int i) const;
    MotionSequence speakerSequence(int i) const;
    // Validates sizes against count/frames; Shape error naming the field otherwise.
    Status validate(const std::string& where) const;
};

struct L2LReadOptions {
    // Which person listens: 0 (p0) or 1 (p1); -1 picks the released convention from the channel
    // folder's name (p1 for "fallon", p0 otherwise).
    int listenerSide = -1;
    // Read the audio features (the largest array); false leaves `audio` empty.
    bool readAudio = true;
};

// Listener side chosen by the released convention for a channel folder path.
int defaultListenerSide(const std::string& channelDir);

// Reads `<channelDir>/<split>/p{L}_list_faces_clean_deca.npy` with
// `p{1-L}_speak_{faces,audio,files}_clean_deca.npy`. T is the listener array's (64 in the released
// data; synth's window_frames otherwise); the paired arrays must have T (audio 4T) frames. Errors
// name the file and the problem (missing, wrong rank/extent, row counts that differ between the
// paired files).
Result<L2LSplit> readL2LSplit(const std::string& channelDir, const std::string& split,
                              const L2LReadOptions& options = {});
// Writes the same files with 184-wide faces (detail columns zero) and float32 dtype.
Status writeL2LSplit(const std::string& channelDir, const std::string& split, const L2LSplit& data,
                     int listenerSide = 0);

// True if `dir` looks like a channel folder (has train/ or test/ with L2L arrays).
bool isL2LChannelFolder(const std::string& dir);

// A seeded train/validation split of `count` items (a fixed Fisher-Yates shuffle from Rng).
struct SplitIndices {
    std::vector<int> train;
    std::vector<int> validation;
};
SplitIndices seededSplit(int count, double validationFraction, uint64_t seed);

}  // namespace ls
