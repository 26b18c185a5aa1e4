#pragma once

#include <cstdint>

namespace ls {

// The rule every sampled token follows (the Generator, its takes and the inspector's predicted
// usage, through pickCode below; docs/model.md, "Generation"): keep the nucleus of `p` (K
// probabilities, guided and tempered, summing to 1) of mass `topP`, largest first; then pick the
// code with the largest log p(c) + G(c), where G(c) is Gumbel noise fixed by (`seed`, c). That is
// an exact draw from the renormalised nucleus, and because every code has its own fixed noise, a
// window whose distribution moved a little keeps its code: what makes a resample stay local. Ties
// go to the lower code id. `codes` >= 1.
int pickToken(const float* p, int codes, double topP, uint64_t seed);

// The code of a window: pickToken over the K = `codes` codes, or for factored codes
// (`faceCodes` F > 0, code = head * F + face; docs/model.md, "Factored codes") a head code and a
// face code, each by pickToken from its marginal of `p` with its own nucleus of mass `topP` and
// its own noise (seeds mixed from `seed`), so a window whose head distribution moved little
// keeps its head code whatever its face does. Each nucleus holds top-p of its own codebook's
// mass, so the pair's holds about top-p squared of the whole.
int pickCode(const float* p, int codes, int faceCodes, double topP, uint64_t seed);

// Factored codes (`faceCodes` F > 0): the probabilities of code's head part and of its face part,
// the marginals of `p` (K = `codes` values) that pickCode draws each from; for a single codebook
// (F = 0) both are p[code]. What the studio shows beside a code, where the pair's probability
// is a product of two marginals and small by construction.
struct CodeMarginals {
    double head = 0, face = 0;
};
CodeMarginals codeMarginals(const float* p, int codes, int faceCodes, int code);

// Factored codes' two temperatures, in place: logits z[codes] over codes head * F + face
// (`faceCodes` F) become the head's log-marginal / `headT` + the face's / `faceT` (log-sum-exp
// over the other codebook: for a head part plus a face part, each part up to a constant). The
// face's log-marginal comes from `faceZ` (another K logits, e.g. guided at the face's own
// scale) where given, from z otherwise. The Generator and the inspector's predictions temper
// factored logits so before the softmax.
void temperFactored(double* z, const double* faceZ, int codes, int faceCodes, double headT,
                    double faceT);

}  // namespace ls
