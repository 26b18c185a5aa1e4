#include "core/model/generator.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <thread>

#include "core/base/rng.h"
#include "core/model/nn/modelstate.h"
#include "core/model/tokenpick.h"

namespace ls {

namespace {
constexpr int64_t kEncodeChunk = 128;  // windows per batched speaker-encoder call
constexpr int kMaxStepPast = 64;       // past windows the stepper's index buffer holds
constexpr int64_t kOverlapChunk = 4;   // spans per decoder call while generate() is stepping

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}
}  // namespace

// What a generator runs: the loaded bundle and the settings its config implies. Shared by a
// generator and its tail, and never changed after create().
struct GeneratorModel {
    std::shared_ptr<const ModelBundle> bundle;
    ModelConfig config;
    int past = 4, codes = 0;
    // Decoding: spans of `span` tokens every `stride` tokens.
    int span = 4, stride = 3;

    // config.clipEdges: with held edges, the past of a clip's first windows is the code of a
    // listener at rest (NoVQ models: zero, mean, motion) and the speaker context holds the
    // clip's first and last frames; otherwise the past is masked (-1, as are windows not derived
    // yet) and the speaker context is zero-padded.
    bool heldEdges = false;
    int restCode = -1;

    explicit GeneratorModel(std::shared_ptr<const ModelBundle> b)
        : bundle(std::move(b)),
          config(bundle->config()),
          past(config.predictor.pastTokens),
          codes(config.vq.codebookSize),
          span(config.vq.tokensPerSpan()),
          // Spans overlap by one window: enough to cross-fade the seam, at 4/3 of the decoding
          // work of back-to-back spans.
          stride(std::max(1, span - 1)),
          heldEdges(config.clipEdges == ClipEdges::Held),
          restCode(heldEdges ? bundle->restCode() : -1) {}
};

// One clip's generation state over a shared GeneratorModel: the speaker context, the token
// track, the caches of distributions and decoded spans, the per-clip runners and the profile.
// Queries that run the network (logits, distribution) change the profile and the stepper's
// buffers, so they are not const.
struct Generator::Impl {
    explicit Impl(std::shared_ptr<const GeneratorModel> m)
        : model(std::move(m)),
          config(model->config),
          past(model->past),
          codes(model->codes),
          span(model->span),
          stride(model->stride),
          vq(model->bundle->state().vq),
          predictor(model->bundle->state().predictor) {}

    const std::shared_ptr<const GeneratorModel> model;
    const ModelConfig& config;
    const int past, codes, span, stride;
    // Handles to the bundle's modules (libtorch's forward is not const; inference leaves the
    // weights as they are).
    nn::VqVae vq;
    nn::Predictor predictor;
    uint64_t projectSeed = 0;
    int frames = 0, windows = 0;
    // Windows [0, ready) have their speaker context; the rest wait for a tail (GeneratorTail).
    int ready = 0;
    // The normalised, zero-padded speaker input of each encoder batch not encoded yet (audio
    // [4 F, 128] and motion [F, 56] for the batch's windows and their context; batches overlap
    // by the context): each is released once encoded, so a long clip's tail holds less and
    // less of it.
    struct PendingBatch {
        torch::Tensor audio, motion;
    };
    std::vector<PendingBatch> pending;
    torch::Tensor speakerTokens;  // [K, P+1, Df]; models without a stepper only
    // The per-window step of token predictors (NoVQ models run the module itself).
    std::unique_ptr<nn::PredictorStepper> stepper;
    // The VQ decoder's transformer stack for inference (token models).
    std::unique_ptr<nn::VqDecoderRunners> decoderRunner;
    GeneratorProfile profile;
    std::vector<TokenEntry> entries;
    std::vector<SamplingParams> params;
    std::vector<std::vector<float>> probabilities;  // per window, after temperature
    // Per code and intent (SamplingParams::steer), [K, kIntents] double; undefined: none set.
    torch::Tensor steering;
    // Decoding cache: the spans' first windows, their motion and whether it is stale.
    std::vector<int> spanStarts;
    std::vector<torch::Tensor> spanMotion;  // [span * 8, 56] normalised
    std::vector<char> spanDirty;
    std::vector<torch::Tensor> windowMotion;  // NoVQ: [8, 56] per window
    MotionSequence motion;
    bool motionDirty = true;

    // The seed of a draw for a window with seed `windowSeed` (pickToken's per-code noise).
    uint64_t drawSeed(uint64_t windowSeed) const { return mixSeed(projectSeed, windowSeed); }

    // A code from window distribution `p` ([K], summing to 1) with nucleus `topP` and draw seed
    // `seed`, by pickCode (for factored codes the head and the face apart).
    int pick(const std::vector<float>& p, double topP, uint64_t seed) const {
        return pickCode(p.data(), codes, config.vq.faceCodes, topP, seed);
    }

    // Logits for window k from the current tokens ([K] codes, or NoVQ window motion); with
    // `withNull` (token models only) [2, K]: the clip's speaker, then the null speaker the
    // predictor was trained with (classifier-free guidance). With `parts` (factored codes, with
    // a stepper only) the H + F part logits of each row instead (PredictorStepper::logitParts).
    torch::Tensor logits(int k, bool withNull = false, bool parts = false) {
        c10::InferenceMode inference;
        const auto start = Clock::now();
        ++profile.steps;
        if (stepper) {
            int64_t pastCodes[kMaxStepPast];
            for (int j = 0; j < past; ++j) {
                const int w = k - past + j;
                pastCodes[j] = w >= 0 ? entries[size_t(w)].code : model->restCode;
            }
            torch::Tensor out;
            if (parts)
                out = withNull ? stepper->guidedLogitParts(k, pastCodes)
                               : stepper->logitParts(k, pastCodes);
            else
                out =
                    withNull ? stepper->guidedLogits(k, pastCodes) : stepper->logits(k, pastCodes);
            profile.stepMs += msSince(start);
            return out;
        }
        const bool noVq = config.predictor.noVq;
        torch::Tensor pastInput = noVq ? torch::zeros({1, past, kWindowFrames * 56})
                                       : torch::zeros({1, past}, torch::kLong);
        torch::Tensor visible = torch::zeros({1, past}, torch::kBool);
        for (int j = 0; j < past; ++j) {
            const int w = k - past + j;
            if (w < 0) {  // before the clip: at rest (zero motion, the rest code) or masked
                if (model->heldEdges) {
                    if (!noVq)
                        pastInput[0][j] = model->restCode;
                    visible[0][j] = true;
                }
                continue;
            }
            if (noVq) {
                if (!windowMotion[size_t(w)].defined())
                    continue;
                pastInput[0][j] = windowMotion[size_t(w)].reshape({-1});
            } else {
                if (entries[size_t(w)].code < 0)
                    continue;
                pastInput[0][j] = entries[size_t(w)].code;
            }
            visible[0][j] = true;
        }
        torch::Tensor speaker = speakerTokens.narrow(0, k, 1);
        torch::Tensor out;
        if (withNull)  // both in one batch: [2, K]
            out = predictor(torch::cat({speaker, torch::zeros_like(speaker)}, 0),
                            pastInput.expand({2, past}).contiguous(),
                            visible.expand({2, past}).contiguous());
        else
            out = predictor(speaker, pastInput, visible)[0];  // [K] or [8*56]
        profile.stepMs += msSince(start);
        return out;
    }

    // Encodes the speaker tokens of windows [start, start + kEncodeChunk) (fewer at the clip
    // end) from their pending batch, into the stepper (or, without one, appends them to
    // `chunks`), and releases the batch. Every path encodes the same batches (multiples of
    // kEncodeChunk from window 0), so a clip split into head and tail gets the same bits as one
    // encoded at once.
    void encodeBatch(int64_t start, std::vector<torch::Tensor>* chunks) {
        c10::InferenceMode inference;
        const auto begin = Clock::now();
        const int64_t w = kWindowFrames, f = config.predictor.speakerFrames();
        const int64_t n = std::min<int64_t>(kEncodeChunk, windows - start);
        PendingBatch batch = std::move(pending.at(size_t(start / kEncodeChunk)));
        TORCH_CHECK(batch.audio.defined(), "Generator: speaker batch at window ", start,
                    " is not pending");
        std::vector<torch::Tensor> a, m;
        for (int64_t i = 0; i < n; ++i) {
            a.push_back(batch.audio.narrow(0, 4 * i * w, 4 * f));
            m.push_back(batch.motion.narrow(0, i * w, f));
        }
        torch::Tensor out = predictor->speakerEncoder()(torch::stack(a), torch::stack(m));
        if (stepper)
            stepper->appendSpeaker(out);
        else
            chunks->push_back(std::move(out));
        profile.speakerEncodeMs += msSince(begin);
    }

    // Whether every window of span s has a token (spans with underived windows are not decoded:
    // their frames show the rest pose).
    bool spanComplete(size_t s) const {
        for (int j = 0; j < span; ++j)
            if (entries[size_t(std::min(spanStarts[s] + j, windows - 1))].code < 0)
                return false;
        return true;
    }

    // Whether window k samples with classifier-free guidance.
    bool guided(int k) const {
        return params[size_t(k)].guidance != 1.0 && config.predictor.hasNullSpeaker();
    }

    // Window k's distribution over codes: guided logits, steered, then temperature; plain loops
    // over the K logits (a handful of tensor operations here cost a predictor step's tenth in
    // dispatch alone).
    std::vector<float> distribution(int k) {
        const SamplingParams& sp = params[size_t(k)];
        const bool g = guided(k);
        const bool steered = sp.steered() && steering.defined() && !config.predictor.noVq;
        // Factored codes, unsteered: the head and face distributions from the predictor's two
        // parts (the same distribution as guidedSoftmax over the K logits, up to rounding, at a
        // fraction of the work); steering's bias is not a sum of parts and takes the K path.
        if (!steered && stepper && stepper->partCount() > 0) {
            const torch::Tensor l = logits(k, g, true).contiguous();
            const int parts = int(stepper->partCount());
            TORCH_CHECK(parts == codes / config.vq.faceCodes + config.vq.faceCodes,
                        "Generator: ", parts, " part logits for ", codes, " codes of ",
                        config.vq.faceCodes, " faces");
            return factoredSoftmax(l.data_ptr<float>(), g ? l.data_ptr<float>() + parts : nullptr,
                                   codes, config.vq.faceCodes, sp.guidance, sp.temperature, config);
        }
        const torch::Tensor l = logits(k, g).contiguous();
        torch::Tensor bias;
        if (steered)
            bias = steeringBias(k, sp).contiguous();
        return guidedSoftmax(l.data_ptr<float>(), g ? l.data_ptr<float>() + codes : nullptr,
                             bias.defined() ? bias.data_ptr<double>() : nullptr, codes, sp.guidance,
                             sp.temperature, config);
    }

    // null + g (speaker - null) over n logits in double (the speaker's alone without `null`),
    // plus `bias` where given.
    static std::vector<double> guide(const float* speaker, const float* null, const double* bias,
                                     int n, double g) {
        std::vector<double> z(static_cast<size_t>(n));
        for (int c = 0; c < n; ++c) {
            double l =
                null ? double(null[c] + float(g) * (speaker[c] - null[c])) : double(speaker[c]);
            if (bias)
                l += bias[c];
            z[size_t(c)] = l;
        }
        return z;
    }

    // softmax(z / temperature), in place.
    static void softmaxInPlace(std::vector<double>& z, double temperature) {
        double top = -std::numeric_limits<double>::infinity();
        for (double& v : z)
            top = std::max(top, v /= temperature);
        double sum = 0;
        for (double& v : z)
            sum += (v = std::exp(v - top));
        for (double& v : z)
            v /= sum;
    }

    // softmax((null + guidance (speaker - null) + bias) / temperature) in double, as float;
    // without `null` the speaker's logits alone, without `bias` none. Factored codes
    // (vq.faceCodes > 0) with a face temperature or guidance of their own: the head's
    // log-marginal of those logits at the temperature, the face's of the logits guided at
    // config.faceGuidance(guidance) at config.faceTemperatureScale x the temperature
    // (temperFactored; steering's bias is added to both).
    static std::vector<float> guidedSoftmax(const float* speaker, const float* null,
                                            const double* bias, int n, double guidance,
                                            double temperature, const ModelConfig& config) {
        const double t = std::max(temperature, 1e-4);
        std::vector<double> z = guide(speaker, null, bias, n, guidance);
        const int faceCodes = config.vq.faceCodes;
        const double faceGuidance = config.faceGuidance(guidance);
        const bool faceGuided = null && faceGuidance != guidance;
        const bool split = faceCodes > 0 && (config.faceTemperatureScale != 1.0 || faceGuided);
        if (split) {  // steering's bias, not a sum of parts, is marginalised with the rest
            const std::vector<double> face =
                faceGuided ? guide(speaker, null, bias, n, faceGuidance) : std::vector<double>();
            temperFactored(z.data(), faceGuided ? face.data() : nullptr, n, faceCodes, t,
                           t * config.faceTemperatureScale);
        }
        softmaxInPlace(z, split ? 1.0 : t);  // temperFactored tempered it
        return std::vector<float>(z.begin(), z.end());
    }

    // Factored codes' distribution from part logits (H = `codes` / `faceCodes` head logits, then
    // the F face logits; `null` the null speaker's, or none): the head's softmax of its guided
    // parts at the temperature times the face's of its parts guided at
    // config.faceGuidance(guidance), at config.faceTemperatureScale x the temperature. The
    // softmax of a sum of parts is the product of the parts' softmaxes, so this is
    // guidedSoftmax's distribution without steering, computed over H + F values instead of K.
    static std::vector<float> factoredSoftmax(const float* speaker, const float* null, int codes,
                                              int faceCodes, double guidance, double temperature,
                                              const ModelConfig& config) {
        const double t = std::max(temperature, 1e-4);
        const int heads = codes / faceCodes;
        std::vector<double> head = guide(speaker, null, nullptr, heads, guidance);
        std::vector<double> face = guide(speaker + heads, null ? null + heads : nullptr, nullptr,
                                         faceCodes, config.faceGuidance(guidance));
        softmaxInPlace(head, t);
        softmaxInPlace(face, t * config.faceTemperatureScale);
        std::vector<float> p(static_cast<size_t>(codes));
        for (int i = 0; i < heads; ++i)
            for (int j = 0; j < faceCodes; ++j)
                p[size_t(i * faceCodes + j)] = float(head[size_t(i)] * face[size_t(j)]);
        return p;
    }

    // The steering term of window k's logits ([K] double): the smile, brow and calm scores
    // times their strengths, and for nods the strength times how far each code's head pitch is
    // from the previous window's code's (half the z difference, so also within [0, 3]): a nod is
    // the head going down and back up, so "more nods" favours a change of pitch from window to
    // window.
    torch::Tensor steeringBias(int k, const SamplingParams& sp) const {
        const torch::Tensor strength =
            torch::tensor({0.0, sp.steer[1], sp.steer[2], sp.steer[3]}, torch::kFloat64);
        torch::Tensor bias = torch::matmul(steering, strength);
        const int prev = k > 0 ? entries[size_t(k - 1)].code : -1;
        if (sp.steer[0] != 0.0 && prev >= 0) {
            const torch::Tensor pitch = steering.select(1, 0);
            bias = bias + sp.steer[0] * 0.5 * (pitch - pitch[prev]).abs();
        }
        return bias;
    }

    void markDirty(int k) {
        motionDirty = true;
        for (size_t s = 0; s < spanStarts.size(); ++s)
            if (k >= spanStarts[s] && k < spanStarts[s] + span)
                spanDirty[s] = 1;
    }

    // Re-derives windows from `from`; stops once `past` consecutive windows past `until` kept
    // their token. Returns the windows whose token changed.
    // Windows past readyWindows() wait for the tail. `final` (optional) is advanced past each
    // window as it becomes final (generate's decoding thread waits on it).
    std::vector<int> derive(int from, int until, bool stopEarly, Progress* progress = nullptr,
                            std::atomic<int>* final = nullptr) {
        std::vector<int> changed;
        int unchangedRun = 0;
        for (int k = std::max(from, 0); k < ready; ++k) {
            if (progress) {
                if (k % 8 == 0)
                    progress->update(k, ready, "generating");
                if (progress->isCancelled())
                    break;
            }
            TokenEntry& e = entries[size_t(k)];
            if (config.predictor.noVq) {
                const torch::Tensor out = logits(k).view({kWindowFrames, 56});
                windowMotion[size_t(k)] = out;
                changed.push_back(k);
                motionDirty = true;
                continue;
            }
            probabilities[size_t(k)] = distribution(k);
            const std::vector<float>& p = probabilities[size_t(k)];
            const int old = e.code;
            if (!e.pinned || e.code < 0 ||
                e.code >= codes)  // a pin without a valid code is sampled
                e.code = pick(p, params[size_t(k)].topP, drawSeed(e.seed));
            e.probability = p[size_t(e.code)];
            if (e.code != old) {
                changed.push_back(k);
                markDirty(k);
                unchangedRun = 0;
            } else {
                ++unchangedRun;
            }
            if (final)
                final->store(k + 1, std::memory_order_release);
            // The predictor sees only `past` earlier tokens: once that many in a row are as before,
            // every later window has exactly its old context.
            if (stopEarly && k >= until && unchangedRun >= past)
                break;
        }
        return changed;
    }

    // Sets window k by hand (pinned) and re-derives what follows. Window k counts as changed even
    // if its code is the same, so the P windows that see it are always re-derived.
    std::vector<int> commit(int k, int code, TokenOrigin origin, uint64_t seed) {
        TokenEntry& e = entries[size_t(k)];
        const bool changedHere = e.code != code;
        e.code = code;
        e.seed = seed;
        e.pinned = true;
        e.origin = origin;
        markDirty(k);
        std::vector<int> changed = derive(k, k + past, true);
        if (changedHere && std::find(changed.begin(), changed.end(), k) == changed.end())
            changed.insert(changed.begin(), k);
        return changed;
    }

    // Decodes spans[0, n) as one batch on the calling thread's threads and stores their motion.
    void decodeSpans(const size_t* spans, int64_t n) {
        c10::InferenceMode inference;  // thread-local: set on each worker
        torch::Tensor idx = torch::empty({n, span}, torch::kLong);
        int64_t* id = idx.data_ptr<int64_t>();
        for (int64_t i = 0; i < n; ++i)
            for (int j = 0; j < span; ++j) {
                // Short clips repeat the last window.
                const int w = std::min(spanStarts[spans[i]] + j, windows - 1);
                *id++ = std::max(entries[size_t(w)].code, 0);
            }
        const torch::Tensor decoded =
            vq->decodeIndices(idx, decoderRunner.get());  // [n, span*8, 56]
        for (int64_t i = 0; i < n; ++i)
            spanMotion[spans[i]] = decoded[i];
    }

    // Spans are decoded through the decoder runner, whose result for a span is the same bit for
    // bit whatever else is in its batch (each product and kernel call runs per span; see
    // TransformerRunner): a span's motion depends on its tokens alone, never on which other spans
    // an edit touched, so undo, redo and reopened projects give bit-identical motion, and an
    // edit decodes only the spans covering the windows it changed (one or two per window). The
    // dirty spans are split between the threads, each decoding its share as one batch on one
    // thread (oneDNN's own split over threads is not part of that guarantee).
    void decodeDirtySpans() {
        std::vector<size_t> dirty;
        for (size_t s = 0; s < spanStarts.size(); ++s) {
            if (!spanDirty[s])
                continue;
            if (spanComplete(s)) {
                dirty.push_back(s);
            } else {  // not derived (yet): no motion of its own
                spanMotion[s] = torch::Tensor();
                spanDirty[s] = 0;
            }
        }
        if (dirty.empty())
            return;
        const auto start = Clock::now();
        // Inside the parallel region oneDNN and libtorch run single-threaded. A lone span goes
        // through it too (the range is padded to two), so it is decoded on one thread as well.
        const int64_t count = int64_t(dirty.size());
        at::parallel_for(0, std::max<int64_t>(count, 2), 1, [&](int64_t b0, int64_t b1) {
            b1 = std::min(b1, count);
            if (b0 >= b1)
                return;
            decodeSpans(dirty.data() + b0, b1 - b0);
        });
        for (size_t s : dirty)
            spanDirty[s] = 0;
        profile.decodeMs += msSince(start);
        profile.spansDecoded += count;
    }

    // The whole clip, token models: this thread steps every window while a second one decodes
    // the spans whose windows are final (in chunks, in order), and once stepping ends both
    // decode what is left. Each span is decoded on one thread through the runner, as
    // decodeDirtySpans would: the same bits. With one thread (or inside a parallel region) the
    // two tasks run one after the other.
    void generateOverlapped(Progress& progress) {
        std::atomic<int> ready{0};  // windows [0, ready) are final
        std::atomic<bool> stepping{true};
        std::atomic<int64_t> next{0};  // the next span to claim
        const int64_t count = int64_t(spanStarts.size());
        auto lastWindow = [&](int64_t s) {
            return std::min(spanStarts[size_t(s)] + span, windows);
        };
        // Per task: decoding time, spans decoded, an exception to rethrow after the region.
        double decodeMs[2] = {0, 0};
        int64_t decoded[2] = {0, 0};
        std::exception_ptr failure[2];
        auto decodeShare = [&](int task) {
            for (;;) {
                const int64_t first = next.fetch_add(kOverlapChunk);
                if (first >= count)
                    return;
                const int64_t end = std::min(count, first + kOverlapChunk);
                // Wait until the chunk's windows are final; if stepping ended before (cancelled),
                // leave the rest dirty: motion() decodes it on demand.
                // A step takes ~0.1-0.4 ms: sleep briefly rather than spin a core.
                while (ready.load(std::memory_order_acquire) < lastWindow(end - 1)) {
                    if (!stepping.load(std::memory_order_acquire) &&
                        ready.load(std::memory_order_acquire) < lastWindow(end - 1))
                        return;
                    std::this_thread::sleep_for(std::chrono::microseconds(50));
                }
                std::vector<size_t> spans;
                for (int64_t s = first; s < end; ++s)
                    if (spanDirty[size_t(s)])
                        spans.push_back(size_t(s));
                if (spans.empty())
                    continue;
                const auto start = Clock::now();
                decodeSpans(spans.data(), int64_t(spans.size()));
                for (size_t s : spans)
                    spanDirty[s] = 0;
                decodeMs[task] += msSince(start);
                decoded[task] += int64_t(spans.size());
            }
        };
        // Task 0 steps (on the calling thread, which reports progress), then decodes; task 1
        // decodes. Inside the region oneDNN and libtorch run single-threaded.
        at::parallel_for(0, 2, 1, [&](int64_t b0, int64_t b1) {
            for (int64_t task = b0; task < b1; ++task) {
                try {
                    if (task == 0) {
                        struct EndStepping {
                            std::atomic<bool>& flag;
                            ~EndStepping() { flag.store(false, std::memory_order_release); }
                        } endStepping{stepping};
                        derive(0, windows, false, &progress, &ready);
                    }
                    decodeShare(int(task));
                } catch (...) {
                    failure[task] = std::current_exception();
                }
            }
        });
        for (const std::exception_ptr& e : failure)
            if (e)
                std::rethrow_exception(e);
        // Thread time over the threads used: comparable with decodeDirtySpans' wall time (the
        // part of it that overlapped the steps is hidden from the clip's total).
        const int threads = at::in_parallel_region() ? 1 : std::min(2, at::get_num_threads());
        profile.decodeMs += (decodeMs[0] + decodeMs[1]) / threads;
        profile.spansDecoded += decoded[0] + decoded[1];
    }

    void rebuildMotion() {
        const NormStats& stats = model->bundle->listenerStats();
        const int paddedFrames = windows * kWindowFrames;
        MotionMatrix m = MotionMatrix::Zero(paddedFrames, kMotionDims);
        if (config.predictor.noVq) {
            for (int k = 0; k < windows; ++k) {
                if (!windowMotion[size_t(k)].defined())
                    continue;
                const torch::Tensor t = windowMotion[size_t(k)].contiguous();
                std::copy_n(t.data_ptr<float>(), kWindowFrames * kMotionDims,
                            m.data() + size_t(k) * kWindowFrames * kMotionDims);
            }
        } else {
            decodeDirtySpans();
            const auto start = Clock::now();
            // Cross-fade: consecutive spans overlap by span - stride windows; inside the overlap
            // one span's weight rises as the other's falls (sin^2 ramps), elsewhere it is 1.
            const int spanFrames = span * kWindowFrames;
            const int overlap = std::max(1, (span - stride) * kWindowFrames);
            std::vector<double> weight(static_cast<size_t>(spanFrames), 1.0);
            for (int t = 0; t < std::min(overlap, spanFrames); ++t) {
                const double ramp = std::pow(std::sin(0.5 * M_PI * (t + 0.5) / overlap), 2);
                weight[size_t(t)] = std::min(weight[size_t(t)], ramp);
                weight[size_t(spanFrames - 1 - t)] =
                    std::min(weight[size_t(spanFrames - 1 - t)], ramp);
            }
            std::vector<double> total(static_cast<size_t>(paddedFrames), 0.0);
            Eigen::MatrixXd acc = Eigen::MatrixXd::Zero(paddedFrames, kMotionDims);
            for (size_t s = 0; s < spanStarts.size(); ++s) {
                if (!spanMotion[s].defined())
                    continue;
                const torch::Tensor t = spanMotion[s].contiguous();
                const float* p = t.data_ptr<float>();
                for (int f = 0; f < spanFrames; ++f) {
                    const int frame = spanStarts[s] * kWindowFrames + f;
                    if (frame >= paddedFrames)
                        break;
                    const double w = weight[size_t(f)];
                    total[size_t(frame)] += w;
                    for (int c = 0; c < kMotionDims; ++c)
                        acc(frame, c) += w * p[f * kMotionDims + c];
                }
            }
            for (int f = 0; f < paddedFrames; ++f)
                if (total[size_t(f)] > 0)
                    m.row(f) = (acc.row(f) / total[size_t(f)]).cast<float>();
            profile.assembleMs += msSince(start);
        }
        stats.denormalize(m);
        motion = MotionSequence(m.topRows(frames), kDefaultFps);
        motionDirty = false;
    }
};

Generator::Generator(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
Generator::~Generator() = default;
Generator::Generator(Generator&&) noexcept = default;
Generator& Generator::operator=(Generator&&) noexcept = default;

Result<Generator> Generator::create(std::shared_ptr<const ModelBundle> bundle,
                                    const Eigen::MatrixXf& mel, const MotionSequence* speakerMotion,
                                    uint64_t projectSeed, Progress& progress, int headWindows) {
    const ModelConfig& config = bundle->config();
    const SpeakerInput input = config.predictor.speakerInput;
    if (mel.cols() != 128 || mel.rows() % 4 != 0 || mel.rows() == 0)
        return makeError(ErrorCode::Shape,
                         "speaker audio features: expected (4 x frames) x 128, found " +
                             std::to_string(mel.rows()) + " x " + std::to_string(mel.cols()));
    for (Eigen::Index i = 0; i < mel.size(); ++i)
        if (!std::isfinite(mel.data()[i]))
            return makeError(ErrorCode::Value, "speaker audio features hold NaN or Inf");
    const int frames = int(mel.rows() / 4);
    if (input != SpeakerInput::Audio && !speakerMotion)
        return makeError(ErrorCode::NotFound,
                         "model " + bundle->id() + " (speaker input '" + speakerInputName(input) +
                             "') needs speaker motion; give a speaker motion track or use an "
                             "audio-only model");
    if (speakerMotion && std::abs(speakerMotion->fps() - kDefaultFps) > 1e-6)
        return makeError(ErrorCode::Unsupported,
                         "speaker motion is at " + std::to_string(speakerMotion->fps()) +
                             " fps; the model runs at 30 fps (resample the motion first)");
    if (speakerMotion && std::abs(speakerMotion->frames() - frames) > int(kDefaultFps))
        return makeError(ErrorCode::Mismatch,
                         "speaker motion has " + std::to_string(speakerMotion->frames()) +
                             " frames but the audio covers " + std::to_string(frames));
    if (speakerMotion)
        LS_TRY(speakerMotion->checkFinite("speaker motion"));

    auto impl = std::make_unique<Impl>(std::make_shared<const GeneratorModel>(bundle));
    impl->projectSeed = projectSeed;
    impl->frames = frames;
    impl->windows = (frames + kWindowFrames - 1) / kWindowFrames;

    // Speaker context, normalised and padded before the clip start and after its end (held
    // edges: the first and last frames repeated; else zeros, the training mean), so every window
    // has `past` windows of history and one of lookahead: padded frame j is clip frame j - P*8.
    // Cut into the encoder's batches.
    const int64_t w = kWindowFrames, p = impl->past, k = impl->windows;
    const int64_t f = config.predictor.speakerFrames();
    using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const int64_t motionRows = speakerMotion ? std::min(speakerMotion->frames(), frames) : 0;
    // Padded rows [start, start + n) of a batch into `out` ([n, cols] row-major, zeros),
    // normalised; padded row r is source row r - offset. Rows beyond the source are held at its
    // first or last row with held edges (a mean frame there reads as speech stopping at the clip
    // start: a pause the listener answers), else left at zero, the training mean.
    const bool held = impl->model->heldEdges;
    const auto fillContext = [held](float* out, int64_t n, int64_t start, int64_t offset,
                                    const auto& source, int64_t sourceRows,
                                    const NormStats& stats) {
        const int64_t lo = held ? start : std::max(start, offset);
        const int64_t hi = held ? start + n : std::min(start + n, offset + sourceRows);
        if (sourceRows <= 0 || hi <= lo)
            return;
        const int64_t cols = source.cols();
        Eigen::Map<RowMajor> rows(out + (lo - start) * cols, hi - lo, cols);
        for (int64_t r = lo; r < hi; ++r)
            rows.row(r - lo) = source.row(std::clamp<int64_t>(r - offset, 0, sourceRows - 1));
        stats.normalize(rows);
    };
    impl->pending.resize(size_t((k + kEncodeChunk - 1) / kEncodeChunk));
    for (size_t b = 0; b < impl->pending.size(); ++b) {
        const int64_t start = int64_t(b) * kEncodeChunk;
        const int64_t n = std::min<int64_t>(kEncodeChunk, k - start);
        const int64_t first = start * w, count = (n - 1) * w + f;  // padded frames
        Generator::Impl::PendingBatch& batch = impl->pending[b];
        batch.audio = torch::zeros({4 * count, 128});
        batch.motion = torch::zeros({count, 56});
        fillContext(batch.audio.data_ptr<float>(), 4 * count, 4 * first, 4 * p * w, mel, mel.rows(),
                    bundle->audioStats());
        if (speakerMotion)
            fillContext(batch.motion.data_ptr<float>(), count, first, p * w, speakerMotion->data(),
                        motionRows, bundle->speakerStats());
    }
    {
        c10::InferenceMode inference;
        const bool stepped = !config.predictor.noVq && impl->past <= kMaxStepPast;
        int64_t encodeUntil = k;
        if (stepped && headWindows >= 0)
            encodeUntil =
                std::min<int64_t>(k, (std::max<int64_t>(headWindows, 1) + kEncodeChunk - 1) /
                                         kEncodeChunk * kEncodeChunk);
        if (stepped)
            impl->stepper = std::make_unique<nn::PredictorStepper>(*impl->predictor);
        std::vector<torch::Tensor> chunks;
        for (int64_t start = 0; start < encodeUntil; start += kEncodeChunk) {
            impl->encodeBatch(start, &chunks);
            progress.update(std::min(start + kEncodeChunk, encodeUntil), encodeUntil,
                            "encoding speaker");
            if (progress.isCancelled())
                return makeError(ErrorCode::Cancelled, "speaker encoding cancelled");
        }
        if (!impl->stepper)
            impl->speakerTokens = torch::cat(chunks, 0);  // [K, P+1, Df]
        impl->ready = int(encodeUntil);
        if (!config.predictor.noVq)
            impl->decoderRunner =
                std::make_unique<nn::VqDecoderRunners>(impl->vq->makeDecoderRunners());
    }
    impl->entries.resize(size_t(k));
    for (int64_t i = 0; i < k; ++i)
        impl->entries[size_t(i)].seed = mixSeed(uint64_t(i), 0);
    impl->params.assign(size_t(k), config.sampling);
    impl->probabilities.assign(size_t(k), {});
    impl->windowMotion.assign(size_t(k), torch::Tensor());
    for (int s = 0;; s += impl->stride) {
        const int start = std::min(s, std::max(0, impl->windows - impl->span));
        impl->spanStarts.push_back(start);
        if (start + impl->span >= impl->windows)
            break;
    }
    impl->spanMotion.assign(impl->spanStarts.size(), torch::Tensor());
    impl->spanDirty.assign(impl->spanStarts.size(), 1);
    return Generator(std::move(impl));
}

int Generator::windowCount() const {
    return m_impl->windows;
}
int Generator::frameCount() const {
    return m_impl->frames;
}
int Generator::readyWindows() const {
    return m_impl->ready;
}
int Generator::restCode() const {
    return m_impl->model->restCode;
}

uint64_t Generator::projectSeed() const {
    return m_impl->projectSeed;
}
const std::vector<TokenEntry>& Generator::tokens() const {
    return m_impl->entries;
}
const ModelBundle& Generator::bundle() const {
    return *m_impl->model->bundle;
}

Status Generator::generate(Progress& progress) {
    // The overlap relies on ATen's OpenMP backend running task 0 (the stepping, which never
    // waits) on the calling thread, or both tasks in order on it. A guided step spends a second
    // thread on its null-speaker sequence (PredictorStepper), which gains more than decoding
    // beside the steps: then the spans are decoded after them, by motion(), on both threads.
    bool guided = false;
    for (int k = 0; k < m_impl->windows && !guided; ++k)
        guided = m_impl->guided(k);
    if (m_impl->config.predictor.noVq || !AT_PARALLEL_OPENMP || guided)
        m_impl->derive(0, m_impl->windows, false, &progress);
    else
        m_impl->generateOverlapped(progress);
    if (progress.isCancelled())
        return makeError(ErrorCode::Cancelled, "generation cancelled");
    progress.update(m_impl->windows, m_impl->windows, "generating");
    return {};
}

std::vector<int> Generator::resample(int k) {
    if (k < 0 || k >= m_impl->ready || m_impl->entries[size_t(k)].pinned)
        return {};
    TokenEntry& e = m_impl->entries[size_t(k)];
    e.seed = resampledSeed(e.seed, Resample::Window);
    e.origin = TokenOrigin::Sampled;
    return m_impl->derive(k, k, true);
}

void Generator::setPinned(int k, bool pinned) {
    if (k >= 0 && k < m_impl->ready)
        m_impl->entries[size_t(k)].pinned = pinned;
}

std::vector<int> Generator::setToken(int k, int code) {
    if (k < 0 || k >= m_impl->ready || code < 0 || code >= m_impl->codes)
        return {};
    return m_impl->commit(k, code, TokenOrigin::Manual, m_impl->entries[size_t(k)].seed);
}

std::vector<Take> Generator::takes(int k, int n, uint64_t salt) {
    std::vector<Take> out;
    if (k < 0 || k >= m_impl->ready || m_impl->config.predictor.noVq)
        return out;
    const std::vector<float> p = m_impl->distribution(k);
    for (int i = 0; i < n; ++i) {
        Take t;
        t.seed = mixSeed(m_impl->entries[size_t(k)].seed, mixSeed(salt, uint64_t(i) + 1));
        t.code = m_impl->pick(p, m_impl->params[size_t(k)].topP, m_impl->drawSeed(t.seed));
        t.probability = p[size_t(t.code)];
        out.push_back(t);
    }
    return out;
}

std::vector<int> Generator::applyTake(int k, const Take& take) {
    if (k < 0 || k >= m_impl->ready)
        return {};
    if (take.code < 0 || take.code >= m_impl->codes)
        return {};
    return m_impl->commit(k, take.code, TokenOrigin::Take, take.seed);
}

std::vector<int> Generator::setSampling(int begin, int end, const SamplingParams& params) {
    begin = std::clamp(begin, 0, m_impl->windows);
    end = std::clamp(end, begin, m_impl->windows);
    for (int k = begin; k < end; ++k)
        m_impl->params[size_t(k)] = params;
    return m_impl->derive(begin, end - 1, true);
}

Status Generator::setSteeringScores(const SteeringScores& scores) {
    Impl& g = *m_impl;
    if (g.config.predictor.noVq)
        return makeError(ErrorCode::Unsupported,
                         "steering needs a codebook; this model predicts motion directly");
    if (int(scores.size()) != g.codes)
        return makeError(ErrorCode::Mismatch,
                         "steering scores for " + std::to_string(scores.size()) +
                             " codes; the model has " + std::to_string(g.codes));
    std::vector<double> flat;
    flat.reserve(scores.size() * kIntents);
    for (const auto& row : scores)
        for (float v : row)
            flat.push_back(double(v));
    g.steering = torch::tensor(flat, torch::kFloat64).reshape({g.codes, kIntents});
    for (auto& p : g.probabilities)
        p.clear();
    return {};
}

bool Generator::hasSteeringScores() const {
    return m_impl->steering.defined();
}

SamplingParams Generator::sampling(int k) const {
    if (k < 0 || k >= m_impl->windows)
        return m_impl->config.sampling;
    return m_impl->params.at(size_t(k));
}

void Generator::restoreWindow(int k, const TokenEntry& entry) {
    if (k < 0 || k >= m_impl->windows)
        return;
    m_impl->entries[size_t(k)] = entry;
    m_impl->markDirty(k);
    // Distributions of the windows that see k as context are stale now.
    for (int w = k; w <= std::min(k + m_impl->past, m_impl->windows - 1); ++w)
        m_impl->probabilities[size_t(w)].clear();
}

std::vector<float> Generator::distribution(int k) {
    if (k < 0 || k >= m_impl->ready)
        return {};
    if (m_impl->probabilities[size_t(k)].empty() && !m_impl->config.predictor.noVq)
        return m_impl->distribution(k);
    return m_impl->probabilities[size_t(k)];
}

const GeneratorProfile& Generator::profile() const {
    return m_impl->profile;
}

void Generator::resetProfile() {
    m_impl->profile = GeneratorProfile();
}

const MotionSequence& Generator::motion() {
    if (m_impl->motionDirty)
        m_impl->rebuildMotion();
    return m_impl->motion;
}

// ---- The tail of a clip opened with a head ----

struct GeneratorTail::Impl {
    int begin = 0;  // the generator's readyWindows() when the tail was taken
    // A copy of the generator's small state (tokens, seeds, sampling) over the same
    // GeneratorModel, with its pending input; its own stepper and decoder runner, built in run().
    std::unique_ptr<Generator::Impl> shadow;
};

GeneratorTail::GeneratorTail() : m_impl(std::make_unique<Impl>()) {}
GeneratorTail::~GeneratorTail() = default;
GeneratorTail::GeneratorTail(GeneratorTail&&) noexcept = default;

int GeneratorTail::firstWindow() const {
    return m_impl->begin;
}

std::unique_ptr<GeneratorTail> Generator::takeTail() {
    Impl& g = *m_impl;
    if (g.ready >= g.windows)
        return nullptr;
    auto shadow = std::make_unique<Impl>(g.model);
    Impl& t = *shadow;
    t.projectSeed = g.projectSeed;
    t.frames = g.frames;
    t.windows = g.windows;
    t.ready = g.ready;
    t.pending = std::move(g.pending);  // the tail encodes (and releases) them
    g.pending.assign(t.pending.size(), {});
    t.entries = g.entries;
    t.params = g.params;
    t.steering = g.steering;
    t.probabilities.assign(size_t(g.windows), {});
    t.spanStarts = g.spanStarts;
    t.spanMotion.assign(g.spanStarts.size(), torch::Tensor());
    t.spanDirty.assign(g.spanStarts.size(), 0);
    std::unique_ptr<GeneratorTail> tail(new GeneratorTail());
    tail->m_impl->begin = g.ready;
    tail->m_impl->shadow = std::move(shadow);
    return tail;
}

Status GeneratorTail::run(Progress& progress) {
    Generator::Impl& t = *m_impl->shadow;
    c10::InferenceMode inference;
    if (!t.stepper)
        t.stepper = std::make_unique<nn::PredictorStepper>(*t.predictor, m_impl->begin);
    if (!t.decoderRunner)
        t.decoderRunner = std::make_unique<nn::VqDecoderRunners>(t.vq->makeDecoderRunners());
    const int begin = m_impl->begin;
    // Batch by batch: encode, derive, and decode the spans inside the tail whose windows are
    // all derived (those reaching back before it are the generator's), so no step holds more
    // than one batch's activations.
    while (t.ready < t.windows) {
        const int start = t.ready;
        t.encodeBatch(start, nullptr);
        t.ready = std::min(t.windows, start + int(kEncodeChunk));
        t.derive(start, t.ready, false);
        // Windows past t.ready are still -1, so a complete span lies inside what is derived
        // (the clip's last spans, which repeat its last window, once the last batch is).
        for (size_t s = 0; s < t.spanStarts.size(); ++s)
            t.spanDirty[s] =
                t.spanStarts[s] >= begin && !t.spanMotion[s].defined() && t.spanComplete(s);
        t.decodeDirtySpans();
        progress.update(t.ready - begin, t.windows - begin, "generating the rest of the clip");
        if (progress.isCancelled())
            return makeError(ErrorCode::Cancelled, "generation cancelled");
    }
    return {};
}

std::vector<int> Generator::finishTail(GeneratorTail&& tail) {
    Impl& g = *m_impl;
    if (!tail.m_impl->shadow || tail.m_impl->begin != g.ready)
        return {};  // not this generator's current tail
    Impl& t = *tail.m_impl->shadow;
    for (size_t b = 0; b < t.pending.size(); ++b)  // what the tail did not encode
        if (t.pending[b].audio.defined())
            g.pending[b] = std::move(t.pending[b]);
    if (!t.stepper)
        return {};  // never run
    const int begin = g.ready, end = t.ready;
    g.stepper->appendBlocksOf(std::move(*t.stepper));
    g.ready = end;
    g.profile.speakerEncodeMs += t.profile.speakerEncodeMs;
    g.profile.stepMs += t.profile.stepMs;
    g.profile.decodeMs += t.profile.decodeMs;
    g.profile.steps += t.profile.steps;
    g.profile.spansDecoded += t.profile.spansDecoded;
    // The tail derived from the track as it was when it was taken: if the windows it saw as
    // context, or its own windows' seeds, pins or sampling, changed since, derive them here.
    // Steering scores set since change the steered windows' distributions too.
    bool same = g.steering.defined() == t.steering.defined() &&
                (!g.steering.defined() || torch::equal(g.steering, t.steering));
    for (int k = std::max(0, begin - g.past); k < end && same; ++k) {
        const TokenEntry &a = g.entries[size_t(k)], &b = t.entries[size_t(k)];
        same = g.params[size_t(k)] == t.params[size_t(k)] && a.seed == b.seed &&
               a.pinned == b.pinned && (k >= begin || a.code == b.code);
    }
    if (!same)
        return g.derive(begin, end, false);
    std::vector<int> changed;
    for (int k = begin; k < end; ++k) {
        if (g.entries[size_t(k)].code != t.entries[size_t(k)].code)
            changed.push_back(k);
        g.entries[size_t(k)] = t.entries[size_t(k)];
        g.probabilities[size_t(k)] = std::move(t.probabilities[size_t(k)]);
    }
    for (size_t s = 0; s < g.spanStarts.size(); ++s) {
        const int first = g.spanStarts[s], last = std::min(first + g.span, g.windows);
        if (last <= begin || first >= end)
            continue;  // untouched by the tail
        if (first >= begin && t.spanMotion[s].defined()) {
            g.spanMotion[s] = t.spanMotion[s];
            g.spanDirty[s] = 0;
        } else {
            g.spanDirty[s] = 1;  // reaches back before the tail: decoded here on demand
        }
    }
    g.motionDirty = true;
    return changed;
}

}  // namespace ls
