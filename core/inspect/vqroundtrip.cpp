#include "core/inspect/vqroundtrip.h"

#include <cmath>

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
    for (int c = 0; c < kMotionDims; ++c) {
        // Two passes in double: means, then moments.
        double sumIn = 0, sumOut = 0;
        const double n = double(split.count) * frames;
        auto input = [&](int i, int t) {
            return double(split.listener[(size_t(i) * split.frames + t) * kMotionDims + c]);
        };
        for (int i = 0; i < split.count; ++i) {
            for (int t = 0; t < frames; ++t) {
                sumIn += input(i, t);
                sumOut += decoded[size_t(i)].data()(t, c);
            }
        }
        const double meanIn = sumIn / n, meanOut = sumOut / n;
        double varIn = 0, varOut = 0, cov = 0, absErr = 0;
        for (int i = 0; i < split.count; ++i) {
            for (int t = 0; t < frames; ++t) {
                const double a = input(i, t), b = decoded[size_t(i)].data()(t, c);
                varIn += (a - meanIn) * (a - meanIn);
                varOut += (b - meanOut) * (b - meanOut);
                cov += (a - meanIn) * (b - meanOut);
                absErr += std::abs(a - b);
            }
        }
        ChannelRoundTrip& ch = r.channels[size_t(c)];
        ch.channel = c;
        ch.inputStd = std::sqrt(varIn / n);
        ch.decodedStd = std::sqrt(varOut / n);
        ch.correlation = varIn > 0 && varOut > 0 ? cov / std::sqrt(varIn * varOut) : 0.0;
        ch.meanAbsError = absErr / n;
    }
    return r;
}

}  // namespace ls
