#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "core/base/progress.h"
#include "core/base/result.h"
#include "core/model/modelbundle.h"
#include "core/motion/motionsequence.h"
#include "core/types/tokentrack.h"

namespace ls {

// Where a Generator's time went, accumulated since create() or the last resetProfile()
// (milliseconds; for `listener-cli bench`).
struct GeneratorProfile {
    double speakerEncodeMs = 0;  // create(): the batched speaker encoder + step precomputation
    double stepMs = 0;           // predictor steps (one per derived window, takes, distributions)
    double decodeMs = 0;         // VQ decoding of token spans to motion
    double assembleMs = 0;       // cross-fading the decoded spans into the motion sequence
    int64_t steps = 0;           // predictor steps run
    int64_t spansDecoded = 0;    // token spans decoded
};

class GeneratorTail;

// The generation engine the studio and CLI drive (ARCHITECTURE.md, "Generation semantics").
// Left to right over windows; window k is sampled from p(s_k | speaker context, previous
// tokens) with guidance, temperature + top-p, by pickCode (core/model/tokenpick.h: Gumbel-max
// over the nucleus, with per-code noise fixed by (project seed, window seed)). The speaker side is
// encoded once per clip, batched. Everything is deterministic for the same inputs, seeds and edits.
class Generator final {
public:
    ~Generator();
    Generator(Generator&&) noexcept;
    Generator& operator=(Generator&&) noexcept;

    // `mel`: (4 * frames) x 128 features from MelSpectrogram::computeForMotion with the
    // bundle's config().audio; `speakerMotion` may be null for audio-only models (others fail
    // with NotFound). Motion longer/shorter than the audio by over a second: Mismatch.
    // `headWindows` >= 0 (token models): encode the speaker context of the first windows only
    // (rounded up to the encoder's batch); the rest comes from takeTail() / finishTail(), so a
    // long clip is usable before all of it is encoded. The result is the same bit for bit.
    static Result<Generator> create(std::shared_ptr<const ModelBundle> bundle,
                                    const Eigen::MatrixXf& mel, const MotionSequence* speakerMotion,
                                    uint64_t projectSeed, Progress& progress = nullProgress(),
                                    int headWindows = -1);

    int windowCount() const;
    // Windows whose speaker context is encoded: every window, except while a tail is pending.
    // Windows from here on stay underived (code -1, rest pose in motion()) and edits, takes and
    // distributions there do nothing until finishTail.
    int readyWindows() const;
    // The work left after create(..., headWindows): null when every window is ready. The tail
    // shares the generator's read-only inputs and runs on any thread while this generator stays
    // in use on its own thread (it must not be edited meanwhile, or finishTail re-derives).
    std::unique_ptr<GeneratorTail> takeTail();
    // Installs a tail's result (all of it, or the part done before it was cancelled: the rest
    // stays pending for another takeTail). Returns the windows whose token changed.
    std::vector<int> finishTail(GeneratorTail&& tail);
    int frameCount() const;
    // The code a clip's first windows see as their past with held clip edges (a listener at
    // rest: ModelConfig::clipEdges); -1 with mean edges (masked) and for NoVQ models.
    int restCode() const;
    uint64_t projectSeed() const;
    const std::vector<TokenEntry>& tokens() const;
    const ModelBundle& bundle() const;

    // Derives every unpinned window left to right. Cancellable.
    Status generate(Progress& progress = nullProgress());
    // Gives window k a new seed and re-derives the unpinned windows after it (stopping early once
    // pastTokens consecutive re-derived tokens are unchanged). Returns the windows that changed.
    // A pinned window is left alone (returns {}).
    std::vector<int> resample(int k);
    // Pins or unpins window k (its token stays as it is).
    void setPinned(int k, bool pinned);
    // Sets window k to `code` by hand (pinned) and re-derives what follows. Returns changed
    // windows.
    std::vector<int> setToken(int k, int code);
    // n candidates for window k under its current context, each from its own seed; the track
    // does not change (the predictor runs: not const).
    std::vector<Take> takes(int k, int n, uint64_t salt = 1);
    // Commits a take: window k gets its seed and code (pinned), later windows re-derive.
    std::vector<int> applyTake(int k, const Take& take);
    // Sampling settings for windows [begin, end); re-derives from `begin`. Returns changed windows.
    std::vector<int> setSampling(int begin, int end, const SamplingParams& params);
    SamplingParams sampling(int k) const;
    // How strongly each code shows each intent (core/inspect's codeSteeringScores), for windows
    // sampled with SamplingParams::steer; without them steering does nothing. Clears the cached
    // distributions; re-derives nothing (setSampling or resample do). Unsupported for NoVQ
    // models, Mismatch for a score table of another codebook size.
    Status setSteeringScores(const SteeringScores& scores);
    bool hasSteeringScores() const;
    // Restores a saved window exactly (project files): seed, code, pin and origin.
    void restoreWindow(int k, const TokenEntry& entry);

    // The full distribution of window k (guided, after temperature, before top-p), K values
    // summing to 1; computed by the predictor unless cached (not const).
    std::vector<float> distribution(int k);

    // The decoded listener motion (denormalised, frameCount() frames at the model's 30 fps).
    // Decodes overlapping spans of tokens and cross-fades them; only spans touched since the
    // last call are decoded again.
    const MotionSequence& motion();

    const GeneratorProfile& profile() const;
    void resetProfile();

private:
    friend class GeneratorTail;
    struct Impl;
    explicit Generator(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> m_impl;
};

// The rest of a clip: its speaker context encoded, its windows derived and decoded, on a copy
// of the generator's small state (Generator::takeTail).
class GeneratorTail final {
public:
    ~GeneratorTail();
    GeneratorTail(GeneratorTail&&) noexcept;
    // Cancellable between encoder batches; what was done until then is kept.
    Status run(Progress& progress = nullProgress());
    int firstWindow() const;

private:
    friend class Generator;
    GeneratorTail();
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace ls
