#pragma once

#include "core/base/result.h"
#include "core/model/modelbundle.h"
#include "core/types/tokentrack.h"

namespace ls {

// Per code of a bundle's codebook, the measures steering by intent (Intent) reweights with,
// taken on the code's snippet (a run of the code decoded with the VQ decoder, as the
// inspector's code summaries) and standardised over the codebook: (x - median) / (1.4826 MAD),
// clipped to [-3, 3], so a strength s multiplies a code's weight by e^(s z / T), T the window's
// temperature (the steering term joins the guided logits before the temperature). Columns
// (docs/studio.md, "Steering"):
//   0 pitch: the mean head pitch. Nod steering favours codes whose pitch differs from the
//            previous window's code (Generator): a nod is the head going down and back up,
//            not a held pose, so no one code is a nod.
//   1 smile: the mean smile coefficient (expression 1, core/synth)
//   2 brow:  the mean brow-raise coefficient (expression 2)
//   3 calm:  minus the snippet's distance from the codebook's median pose in the model's
//            normalised space, plus its own motion (all columns)
// Unsupported for NoVQ models. Deterministic: the same bundle gives the same scores.
Result<SteeringScores> codeSteeringScores(const ModelBundle& bundle);

// "nod=+1.5,calm=1" (the CLI's --steer) as strengths; Value error naming the bad part.
Result<std::array<double, kIntents>> parseSteering(const std::string& text);

}  // namespace ls
