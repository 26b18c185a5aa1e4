#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/audio/melspectrogram.h"
#include "core/eval/baselines.h"
#include "core/eval/cueresponse.h"
#include "core/model/generator.h"
#include "core/model/modelbundle.h"
#include "core/synth/synthconfig.h"

namespace ls {

// Long-form listener methods for the event-locked evaluation (cueresponse.h): each produces
// listener motion over a whole conversation, not a 64-frame test sequence. docs/evaluation.md,
// "Event-locked evaluation (per cue)", lists what each does.

using CueConversations = std::shared_ptr<const std::vector<CueConversation>>;
using CueMels = std::shared_ptr<const std::vector<Eigen::MatrixXf>>;

// The log-mel features of every conversation's speaker audio over its whole length
// (MelSpectrogram(config).computeForMotion(audio, frames): 4 * frames x 128). NotFound naming
// the conversation (and its audio file) when its audio was not loaded.
Result<CueMels> conversationMels(const std::vector<CueConversation>& conversations,
                                 const MelConfig& config, Progress& progress = nullProgress());

// The model: a Generator over the whole conversation from its speaker audio features and
// speaker motion, every window sampled with the bundle's temperature / top-p, seeded by
// mixSeed(mixSeed(seed, conversation), sample + 1) (as ModelMethod), decoded to raw motion and
// cut / held to the conversation's length. `mels` from conversationMels with the bundle's
// config().audio.
// `sampling`, when given, replaces the bundle's temperature / top-p for every window.
CueMethod modelCueMethod(std::shared_ptr<const ModelBundle> bundle, CueConversations conversations,
                         CueMels mels, std::string label, uint64_t seed, int samples,
                         std::optional<SamplingParams> sampling = std::nullopt);

// "VQ round trip": each conversation's ground-truth listener encoded to the bundle's tokens and
// decoded as generation decodes (roundTripPerformance in core/model/codebook.h). Deterministic.
// What the codebook keeps of every response: the ceiling of the model's row.
CueMethod roundTripCueMethod(std::shared_ptr<const ModelBundle> bundle,
                             CueConversations conversations);

// "Planted policy": the synthetic listener redrawn over each conversation's cues
// (redrawListener, core/synth) with the policy and style of `config`, each sample seeded by
// mixSeed(mixSeed(mixSeed(seed, tag), conversation), sample + 1). Not a method: another take of
// the planted stochastic listener itself, so the figures a perfect model of that policy would
// reach. It shows what the GT row cannot: the GT's random moments avoid the GT's own responses,
// while any other take (a model's, this one's) answers other cues in other ways, and those
// answers land on the GT's random moments. Meaningful where the conversations were planted with
// `config`'s listener (a synthetic corpus' synth_config.json). Errors: InvalidArgument for a
// conversation without frames, Mismatch (naming the conversation) when `config`'s frame rate
// is not a conversation's.
Result<CueMethod> plantedPolicyCueMethod(CueConversations conversations,
                                         std::shared_ptr<const SynthConfig> config, uint64_t seed,
                                         int samples);

// "Random": the listener motion of a random conversation of `pool` (seeded per conversation and
// sample) from its first frame, cut to length (looped when shorter). With an empty pool: the
// ground-truth listener of another evaluated conversation, the same way; with a single
// conversation and no pool: its own listener circularly shifted by a seeded offset of a
// quarter to three quarters of its length.
CueMethod randomCueMethod(CueConversations conversations,
                          std::shared_ptr<const std::vector<MotionSequence>> pool, uint64_t seed,
                          int samples);

// A Table-1 baseline (baselines.h) over whole conversations. "median", "mirror",
// "delayed_mirror", "random_expression" and "random_walk" accept any length and run once per
// conversation; "nn_motion" and "nn_audio" are run on windows of context.train->frames (64)
// frames every half window and cross-faded (triangular weights) over the overlaps. "random" is
// not offered here (randomCueMethod is its long-form version). `mels` may be null for the
// baselines that ignore audio ("median", "mirror", "delayed_mirror", "nn_motion",
// "random_expression"). Errors: those of makeBaseline; InvalidArgument for "random"; NotFound
// when audio features are needed and missing.
Result<CueMethod> baselineCueMethod(const std::string& name, const BaselineContext& context,
                                    CueConversations conversations, CueMels mels, int samples);

// Runs a fixed-length method over a long speaker track: windows of `window` frames every
// `stride` frames (the last one aligned to the end), blended with triangular weights. `mel`
// (4 * frames rows) may be null. The result has speaker.frames() frames.
Result<MotionSequence> chunkedPrediction(ListenerMethod& method, const MotionSequence& speaker,
                                         const Eigen::MatrixXf* mel, int index, int sample,
                                         int window, int stride);

}  // namespace ls
