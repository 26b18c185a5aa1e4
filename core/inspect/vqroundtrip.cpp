#include "core/inspect/vqroundtrip.h"

#include <cmath>

#include "core/metrics/synchrony.h"
#include "core/model/codebook.h"
#include "core/model/modelconfig.h"
#include "core/motion/motionsequence.h"

namespace ls {

std::string motionChannelName(int channel) {
    static const char* kAxes[] = {"x", "y", "z"};
    if (channel < kRotationOffset)
        return "exp " + std::to_string(channel);
    if (channel < kRotationOffset + 3)
        return std::string("rot ") + kAxes[channel - kRotationOffset];
    return std::string("jaw ") + kAxes[(channel - kRotationOffset - 3) % 3];
}

Result<VqRoundTrip> vqRoundTrip(const ModelBundle& bundle, const L2LSplit& split,
                                const std::vector<std::vector<int>>& tokens) {
    if (int(tokens.size()) != split.count || tokens.empty())
        return makeError(ErrorCode::InvalidArgument,
                         "VQ round trip: " + std::to_string(tokens.size()) +
                             " token rows for a split of " + std::to_string(split.count) +
                             " sequences");
    const int frames = int(tokens.front().size()) * kWindowFrames;
    if (frames <= 0 || frames > split.frames)
        return makeError(ErrorCode::InvalidArgument,
                         "VQ round trip: tokens cover " + std::to_string(frames) +
                             " frames of sequences of " + std::to_string(split.frames));
    LS_ASSIGN_OR_RETURN(std::vector<MotionSequence> decoded,
                        decodeTokenBatch(bundle, tokens, /*denormalise=*/true));
    for (const MotionSequence& m : decoded)
        if (m.frames() < frames)
            return makeError(ErrorCode::Shape, "VQ round trip: a decoded sequence of " +
                                                   std::to_string(m.frames()) + " frames");
    VqRoundTrip r;
    r.sequences = split.count;
    r.framesPerSequence = frames;
    r.channels.resize(kMotionDims);
    const size_t n = size_t(split.count) * size_t(frames);
    auto stddev = [n](const std::vector<double>& x) {
        double mean = 0, var = 0;
        for (double v : x)
            mean += v;
        mean /= double(n);
        for (double v : x)
            var += (v - mean) * (v - mean);
        return std::sqrt(var / double(n));
    };
    std::vector<double> input(n), output(n);
    for (int c = 0; c < kMotionDims; ++c) {
        double absErr = 0;
        for (int i = 0; i < split.count; ++i) {
            for (int t = 0; t < frames; ++t) {
                const size_t at = size_t(i) * size_t(frames) + size_t(t);
                input[at] = split.listener[(size_t(i) * split.frames + t) * kMotionDims + c];
                output[at] = decoded[size_t(i)].data()(t, c);
                absErr += std::abs(input[at] - output[at]);
            }
        }
        ChannelRoundTrip& ch = r.channels[size_t(c)];
        ch.channel = c;
        ch.inputStd = stddev(input);
        ch.decodedStd = stddev(output);
        ch.correlation = pearson(input, output);
        ch.meanAbsError = absErr / double(n);
    }
    return r;
}

}  // namespace ls
