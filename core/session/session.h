#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/base/progress.h"
#include "core/base/result.h"
#include "core/model/generator.h"
#include "core/model/modelbundle.h"
#include "core/motion/adjustment.h"
#include "core/session/clip.h"

namespace ls {

// Everything an edit can change: the token track and the per-window sampling settings. Undo
// stores one of these before and after an edit; project files store one.
struct TrackState {
    std::vector<TokenEntry> tokens;
    std::vector<SamplingParams> sampling;
    // Intensity and smoothing over frame ranges, applied after decoding, in order.
    std::vector<MotionAdjustment> adjustments;
};

// The editing session the studio drives (ARCHITECTURE.md): a clip, a model bundle and the
// generator holding the token track. Edits are pure operations on the track that return the
// windows whose token changed; state()/restore() give undo exact snapshots. Not thread-safe:
// one thread at a time (the studio runs generate() on a worker while the GUI waits).
class Session final {
public:
    // Builds the audio features for the bundle and the generator. The bundle must suit the clip:
    // a model that needs speaker motion on a clip without a motion track gives NotFound ("model
    // X uses speaker audio and motion; the clip has no speaker motion track: ..."). Nothing is
    // generated yet (tokens are -1) until generate(). `headWindows` >= 0: only the first
    // windows become ready (Generator::create); the rest comes from takeTail() / finishTail().
    static Result<std::unique_ptr<Session>> create(std::shared_ptr<const Clip> clip,
                                                   std::shared_ptr<const ModelBundle> bundle,
                                                   std::string modelPath, uint64_t seed,
                                                   Progress& progress = nullProgress(),
                                                   int headWindows = -1);
    ~Session();

    const Clip& clip() const;
    std::shared_ptr<const Clip> sharedClip() const;
    const ModelBundle& bundle() const;
    std::shared_ptr<const ModelBundle> sharedBundle() const;
    const std::string& modelPath() const;
    uint64_t seed() const;
    int windowCount() const;
    // Windows that can be derived and edited now (all, unless a tail is pending).
    int readyWindows() const;
    // The rest of a session created with a head (Generator::takeTail): run it on any thread, then
    // install it here with finishTail (which returns the windows whose token changed). Do not
    // edit the session in between, or finishTail derives the tail again on this thread.
    std::unique_ptr<GeneratorTail> takeTail();
    std::vector<int> finishTail(GeneratorTail&& tail);
    int frameCount() const;
    bool generated() const;

    const std::vector<TokenEntry>& tokens() const;
    SamplingParams sampling(int window) const;
    // The window's full distribution (K values, after temperature) for display.
    std::vector<float> distribution(int window) const;

    // Derives every unpinned window. Cancellable; on cancel the track keeps what was derived.
    Status generate(Progress& progress = nullProgress());

    // Edits. Each returns the windows whose token changed (sorted, unique). Out-of-range
    // windows are ignored; pinned windows never change except by setToken / applyTake /
    // setPinned on them.
    std::vector<int> resample(const std::vector<int>& windows);
    std::vector<int> resampleAllUnpinned();
    std::vector<int> setPinned(const std::vector<int>& windows, bool pinned);
    std::vector<int> setToken(int window, int code);
    std::vector<int> applyTake(int window, const Take& take);
    std::vector<int> setSampling(int begin, int end, const SamplingParams& params);
    // Computes the codebook's steering scores (core/inspect/codesteering.h) once, so that
    // windows with SamplingParams::steer are sampled steered; setSampling and restore call it
    // when they need it. Unsupported for a model without a codebook (steering then does
    // nothing).
    Status prepareSteering();
    // Intensity and smoothing (MotionAdjustment): replaces the list, checked against the clip
    // (Value error naming the field). Returns the windows whose motion the old or the new list
    // touches. The tokens stay as they are; motion() applies the list after decoding.
    Result<std::vector<int>> setAdjustments(std::vector<MotionAdjustment> adjustments);
    const std::vector<MotionAdjustment>& adjustments() const;
    // Up to n candidates with distinct codes for a window (fewer when the distribution is
    // peaked); `round` picks a fresh set (0, 1, 2, ...). Changes nothing.
    std::vector<Take> takes(int window, int n, int round = 0) const;

    TrackState state() const;
    // Makes the track exactly `state` (same tokens, seeds, pins, probabilities and sampling).
    // Returns the windows whose token changed. InvalidArgument when the window count differs.
    Result<std::vector<int>> restore(const TrackState& state);

    // The listener motion (frameCount() frames, 30 fps), decoded lazily, with the adjustments
    // applied: what every view and export shows.
    const MotionSequence& motion();
    // The decoded motion before the adjustments.
    const MotionSequence& decodedMotion();

private:
    Session();
    // The windows whose motion changes when the adjustments become `next`.
    std::vector<int> adjustmentsChanged(const std::vector<MotionAdjustment>& next) const;
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace ls
