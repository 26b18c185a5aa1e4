#pragma once

#include <string>
#include <vector>

#include "core/base/result.h"
#include "core/model/modelbundle.h"
#include "core/motion/l2ldataset.h"

namespace ls {

// How much of a split's listener motion the VQ-VAE keeps: every sequence encoded to its tokens
// and decoded again (the best any predictor over this codebook can produce), compared channel
// by channel in raw FLAME units. A decoded std far below the input's means the codebook flattens
// that channel (docs/inspector.md, "VQ round trip").
struct ChannelRoundTrip {
    int channel = 0;
    double inputStd = 0;     // over all compared frames of the split
    double decodedStd = 0;   // of the decoded frames
    double correlation = 0;  // Pearson, input vs decoded (0 when either is constant)
    double meanAbsError = 0;
};

struct VqRoundTrip {
    int sequences = 0;
    int framesPerSequence = 0;               // the frames the tokens cover (whole spans)
    std::vector<ChannelRoundTrip> channels;  // kMotionDims, by channel
};

// `tokens`: encodeListenerSplit(bundle, split). InvalidArgument when they do not match the
// split; Unsupported for NoVQ models (decodeTokenBatch's errors).
Result<VqRoundTrip> vqRoundTrip(const ModelBundle& bundle, const L2LSplit& split,
                                const std::vector<std::vector<int>>& tokens);

// "exp 1", "rot x" (axis-angle; x is the nod axis), "jaw x" ...
std::string motionChannelName(int channel);

}  // namespace ls
