#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "core/base/progress.h"
#include "core/base/result.h"
#include "core/model/modelbundle.h"
#include "core/motion/l2ldataset.h"
#include "core/motion/motionsequence.h"

namespace ls {

// Torch-free access to a bundle's codebook for the inspector (core/inspect, docs/inspector.md):
// the code vectors, the VQ decoder and encoder, and the predictor over dataset windows. All
// functions run in inference mode on the calling thread and leave the bundle unchanged.

// The code vectors, K x d (codebookSize x codeDim; factored codes: K x 2d, the head code's vector
// beside the face code's). Empty (0 x 0) for NoVQ models.
Eigen::MatrixXf codebookVectors(const ModelBundle& bundle);

// Decodes a token sequence with the VQ decoder: 8 frames per token. `codes` must be
// non-empty, each in [0, K); InvalidArgument otherwise (Unsupported for NoVQ models). The
// result is normalised (the model's space) or, with `denormalise`, in raw FLAME units.
Result<MotionSequence> decodeTokens(const ModelBundle& bundle, const std::vector<int>& codes,
                                    bool denormalise = true);
// Decodes many equally long token sequences in one batch (rows of `codes`); same rules.
Result<std::vector<MotionSequence>> decodeTokenBatch(const ModelBundle& bundle,
                                                     const std::vector<std::vector<int>>& codes,
                                                     bool denormalise = true);

// Encodes motion to one code per 8-frame window. The motion is cut into spans of
// config().vq.spanFrames frames (the encoder's input length); frames past the last whole span
// are ignored (Shape error if there is not one whole span). `normalised` says whether the motion
// is already in the model's space (else it is normalised with the listener stats).
Result<std::vector<int>> encodeMotion(const ModelBundle& bundle, const MotionSequence& motion,
                                      bool normalised = false);

// The VQ round trip of a whole performance as generation would play it: `motion` (raw units)
// encoded to its tokens (encodeMotion), every window pinned to its code in a Generator and decoded
// the way generation decodes (overlapping spans, cross-faded), denormalised. What the codebook can
// express of a performance: an upper bound of anything the predictor can sample. The frames past
// the last whole span are held at the last decoded frame, so the result has motion.frames().
Result<MotionSequence> roundTripPerformance(std::shared_ptr<const ModelBundle> bundle,
                                            const MotionSequence& motion);

// The ground-truth listener tokens of every sequence of a split (raw motion, normalised here):
// count rows of frames / 8 codes (whole spans only), as stage 2 of training sees them.
Result<std::vector<std::vector<int>>> encodeListenerSplit(const ModelBundle& bundle,
                                                          const L2LSplit& split,
                                                          Progress& progress = nullProgress());

// The predictor's distribution for every predictable window of a split: window k of sequence i
// for k in [pastTokens, windows), its past the ground-truth tokens `tokens` (from
// encodeListenerSplit), its speaker context (pastTokens + 1 windows of speaker audio and motion)
// from the split, as in training. Rows are ordered by sequence, then window.
struct SplitDistributions {
    std::vector<int> sequence;  // row -> sequence index in the split
    std::vector<int> window;    // row -> window index within the sequence
    // rows x K, softmax(logits / temperature), each row sums to 1; the logits guided by the
    // model's own sampling.guidance (when it was trained with a null speaker), as generation.
    Eigen::MatrixXf probability;
};
// InvalidArgument when `tokens` does not match the split, the split has no audio or the
// sequences are too short; Unsupported for NoVQ models. Cancellable (Cancelled).
Result<SplitDistributions> predictSplit(const ModelBundle& bundle, const L2LSplit& split,
                                        const std::vector<std::vector<int>>& tokens,
                                        double temperature = 1.0,
                                        Progress& progress = nullProgress());

}  // namespace ls
