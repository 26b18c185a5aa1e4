#pragma once

#include <cstdint>

namespace ls {

// The one rule every sampled token follows (the Generator, its takes and the inspector's
// predicted usage; docs/model.md, "Generation"): keep the nucleus of `p` (K probabilities,
// guided and tempered, summing to 1) of mass `topP`, largest first; then pick the code with the
// largest log p(c) + G(c), where G(c) is Gumbel noise fixed by (`seed`, c). That is an exact
// draw from the renormalised nucleus, and because every code has its own fixed noise, a window
// whose distribution moved a little keeps its code: what makes a resample stay local. Ties go
// to the lower code id. `codes` >= 1.
int pickToken(const float* p, int codes, double topP, uint64_t seed);

}  // namespace ls
