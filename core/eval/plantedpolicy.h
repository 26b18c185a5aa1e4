#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "core/base/result.h"
#include "core/eval/listenermethod.h"
#include "core/motion/l2ldataset.h"
#include "core/synth/synthconfig.h"

namespace ls {

// The seed of the planted policy's take `sample` of conversation `conversation` (both rows, per
// cue and Table 1, draw the same takes for the same seed).
uint64_t plantedPolicySeed(uint64_t seed, int conversation, int sample);

// "Planted policy" on the Table 1 protocol: another take of the synthetic corpus' own
// stochastic listener. Test sequence i is a window of a synthetic conversation (its `files`
// strings name the conversation, "test/conv_000", and the frame of each row); its prediction is
// that conversation's planted listener redrawn over the same cues (redrawListener,
// core/synth/conversation.h) with `config`'s policy and style, the draw of sample s seeded by
// (seed, conversation, s), cut to the window. Not a method but a reference row: what a perfect
// model of the planted policy scores (the per-cue evaluation has the same row,
// plantedPolicyCueMethod in cuemethods.h).
//
// Reads <corpusDir>/conversations/<id>/events.json for every conversation the split names.
// Errors: InvalidArgument when the split has no `files` strings or a row's are not a synthetic
// conversation's; those of reading and parsing an event log (naming the file); Mismatch when a
// window reaches past its conversation's "frames".
Result<std::unique_ptr<ListenerMethod>> makePlantedPolicyMethod(const L2LSplit& test,
                                                                const std::string& corpusDir,
                                                                const SynthConfig& config,
                                                                uint64_t seed);

}  // namespace ls
