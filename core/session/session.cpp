#include "core/session/session.h"

#include <algorithm>
#include <set>

#include "core/audio/melspectrogram.h"
#include "core/base/rng.h"
#include "core/inspect/codesteering.h"

namespace ls {

namespace {

std::vector<int> sortedUnique(std::vector<int> v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    return v;
}

}  // namespace

struct Session::Impl {
    std::shared_ptr<const Clip> clip;
    std::shared_ptr<const ModelBundle> bundle;
    std::string modelPath;
    uint64_t seed = 0;
    std::unique_ptr<Generator> generator;
    // Applied to the decoded motion (MotionAdjustment); `adjusted` is the result, rebuilt when
    // an edit may have changed the decoded motion or the adjustments.
    std::vector<MotionAdjustment> adjustments;
    MotionSequence adjusted;
    bool adjustedStale = true;
    bool steeringReady = false;

    // The generator for an edit that may change the decoded motion.
    Generator& edit() {
        adjustedStale = true;
        return *generator;
    }

    std::vector<int> changedSince(const std::vector<TokenEntry>& before) const {
        std::vector<int> out;
        const auto& now = generator->tokens();
        for (size_t k = 0; k < now.size(); ++k)
            if (now[k].code != before[k].code)
                out.push_back(int(k));
        return out;
    }
};

Session::Session() : m_impl(std::make_unique<Impl>()) {}
Session::~Session() = default;

Result<std::unique_ptr<Session>> Session::create(std::shared_ptr<const Clip> clip,
                                                 std::shared_ptr<const ModelBundle> bundle,
                                                 std::string modelPath, uint64_t seed,
                                                 Progress& progress, int headWindows) {
    if (!clip || !bundle)
        return makeError(ErrorCode::InvalidArgument, "a session needs a clip and a model");
    const SpeakerInput input = bundle->config().predictor.speakerInput;
    const MotionSequence* speaker = clip->speakerMotion ? &*clip->speakerMotion : nullptr;
    if (input != SpeakerInput::Audio && !speaker)
        return makeError(ErrorCode::NotFound,
                         (modelPath.empty() ? bundle->id() : modelPath) + ": model " +
                             bundle->id() + " uses speaker " + speakerInputName(input) +
                             " input and the clip '" + clip->name() +
                             "' has no speaker motion track: add one (or a video to track) or "
                             "choose an audio-only model");

    const Eigen::MatrixXf mel =
        MelSpectrogram(bundle->config().audio).computeForMotion(clip->audio, clip->frames);
    if (progress.isCancelled())
        return makeError(ErrorCode::Cancelled, "cancelled");
    const MotionSequence* motion = input == SpeakerInput::Audio ? nullptr : speaker;
    SubProgress genProgress(progress, 0, 100, 100);
    LS_ASSIGN_OR_RETURN(Generator generator,
                        Generator::create(bundle, mel, motion, seed, genProgress, headWindows));
    std::unique_ptr<Session> session(new Session());
    session->m_impl->clip = std::move(clip);
    session->m_impl->bundle = std::move(bundle);
    session->m_impl->modelPath = std::move(modelPath);
    session->m_impl->seed = seed;
    session->m_impl->generator = std::make_unique<Generator>(std::move(generator));
    return session;
}

const Clip& Session::clip() const {
    return *m_impl->clip;
}
std::shared_ptr<const Clip> Session::sharedClip() const {
    return m_impl->clip;
}
const ModelBundle& Session::bundle() const {
    return *m_impl->bundle;
}
std::shared_ptr<const ModelBundle> Session::sharedBundle() const {
    return m_impl->bundle;
}
const std::string& Session::modelPath() const {
    return m_impl->modelPath;
}
uint64_t Session::seed() const {
    return m_impl->seed;
}
int Session::windowCount() const {
    return m_impl->generator->windowCount();
}
int Session::readyWindows() const {
    return m_impl->generator->readyWindows();
}
std::unique_ptr<GeneratorTail> Session::takeTail() {
    return m_impl->generator->takeTail();
}
std::vector<int> Session::finishTail(GeneratorTail&& tail) {
    return m_impl->edit().finishTail(std::move(tail));
}
int Session::frameCount() const {
    return m_impl->generator->frameCount();
}
bool Session::generated() const {
    const auto& t = tokens();
    return !t.empty() &&
           std::all_of(t.begin(), t.end(), [](const TokenEntry& e) { return e.code >= 0; });
}
const std::vector<TokenEntry>& Session::tokens() const {
    return m_impl->generator->tokens();
}
SamplingParams Session::sampling(int window) const {
    return m_impl->generator->sampling(window);
}
std::vector<float> Session::distribution(int window) const {
    return m_impl->generator->distribution(window);
}

Status Session::generate(Progress& progress) {
    return m_impl->edit().generate(progress);
}

std::vector<int> Session::resample(const std::vector<int>& windows) {
    const auto before = tokens();
    for (int k : sortedUnique(windows)) {
        if (k < 0 || k >= windowCount() || tokens()[size_t(k)].pinned)
            continue;
        m_impl->edit().resample(k);
    }
    return m_impl->changedSince(before);
}

std::vector<int> Session::resampleAllUnpinned() {
    const auto before = tokens();
    Generator& g = m_impl->edit();
    for (int k = 0; k < g.readyWindows(); ++k) {
        TokenEntry e = g.tokens()[size_t(k)];
        if (e.pinned)
            continue;
        e.seed = resampledSeed(e.seed, Resample::AllUnpinned);
        e.origin = TokenOrigin::Sampled;
        e.code = -1;  // forces generate() to derive it again
        g.restoreWindow(k, e);
    }
    (void)g.generate();  // nullProgress cannot cancel
    return m_impl->changedSince(before);
}

std::vector<int> Session::setPinned(const std::vector<int>& windows, bool pinned) {
    for (int k : sortedUnique(windows))
        if (k >= 0 && k < windowCount())
            m_impl->generator->setPinned(k, pinned);
    return {};
}

std::vector<int> Session::setToken(int window, int code) {
    if (window < 0 || window >= windowCount() || code < 0 ||
        code >= bundle().config().vq.codebookSize)
        return {};
    const auto before = tokens();
    m_impl->edit().setToken(window, code);
    return m_impl->changedSince(before);
}

std::vector<int> Session::applyTake(int window, const Take& take) {
    if (window < 0 || window >= windowCount())
        return {};
    const auto before = tokens();
    m_impl->edit().applyTake(window, take);
    return m_impl->changedSince(before);
}

Status Session::prepareSteering() {
    if (m_impl->steeringReady)
        return {};
    LS_ASSIGN_OR_RETURN(const SteeringScores scores, codeSteeringScores(*m_impl->bundle));
    LS_TRY(m_impl->generator->setSteeringScores(scores));
    m_impl->steeringReady = true;
    return {};
}

std::vector<int> Session::setSampling(int begin, int end, const SamplingParams& params) {
    if (params.steered())
        (void)prepareSteering();  // a model without a codebook samples unsteered
    const auto before = tokens();
    m_impl->edit().setSampling(begin, end, params);
    return m_impl->changedSince(before);
}

std::vector<Take> Session::takes(int window, int n, int round) const {
    if (window < 0 || window >= windowCount() || n <= 0)
        return {};
    // Candidates with distinct codes: a peaked distribution would otherwise offer the same
    // code several times. Up to 4n draws, in draw order.
    std::vector<Take> out;
    for (const Take& t : m_impl->generator->takes(window, 4 * n, uint64_t(round) + 1)) {
        const bool seen =
            std::any_of(out.begin(), out.end(), [&](const Take& o) { return o.code == t.code; });
        if (!seen)
            out.push_back(t);
        if (int(out.size()) == n)
            break;
    }
    return out;
}

TrackState Session::state() const {
    TrackState s;
    s.tokens = tokens();
    s.adjustments = m_impl->adjustments;
    s.sampling.reserve(s.tokens.size());
    for (int k = 0; k < windowCount(); ++k)
        s.sampling.push_back(sampling(k));
    return s;
}

Result<std::vector<int>> Session::restore(const TrackState& state) {
    const int n = windowCount();
    if (int(state.tokens.size()) != n || int(state.sampling.size()) != n)
        return makeError(ErrorCode::InvalidArgument,
                         "track state has " + std::to_string(state.tokens.size()) +
                             " windows, the session " + std::to_string(n));
    for (size_t i = 0; i < state.adjustments.size(); ++i)
        LS_TRY(checkAdjustment(
            state.adjustments[i], frameCount(),
            "adjustments[" + std::to_string(i) + "] of the clip '" + clip().name() + "'"));
    if (std::any_of(state.sampling.begin(), state.sampling.end(),
                    [](const SamplingParams& p) { return p.steered(); }))
        (void)prepareSteering();
    const auto before = tokens();
    const std::vector<int> adjusted = adjustmentsChanged(state.adjustments);
    Generator& g = m_impl->edit();
    // Sampling first (it re-derives), then every window exactly as saved.
    for (int k = 0; k < n;) {
        int end = k + 1;
        while (end < n && state.sampling[size_t(end)] == state.sampling[size_t(k)])
            ++end;
        bool differs = false;
        for (int j = k; j < end && !differs; ++j)
            differs = g.sampling(j) != state.sampling[size_t(k)];
        if (differs)
            g.setSampling(k, end, state.sampling[size_t(k)]);
        k = end;
    }
    for (int k = 0; k < n; ++k)
        if (g.tokens()[size_t(k)] != state.tokens[size_t(k)])
            g.restoreWindow(k, state.tokens[size_t(k)]);
    m_impl->adjustments = state.adjustments;
    std::vector<int> changed = m_impl->changedSince(before);
    changed.insert(changed.end(), adjusted.begin(), adjusted.end());
    return sortedUnique(std::move(changed));
}

const std::vector<MotionAdjustment>& Session::adjustments() const {
    return m_impl->adjustments;
}

std::vector<int> Session::adjustmentsChanged(const std::vector<MotionAdjustment>& next) const {
    const std::vector<MotionAdjustment>& now = m_impl->adjustments;
    if (now == next)
        return {};
    // The windows any adjustment in either list touches, edges included.
    std::vector<int> windows;
    for (const std::vector<MotionAdjustment>* list : {&now, &next})
        for (const MotionAdjustment& a : *list) {
            const int last = a.lastFrame(frameCount());
            for (int k = a.firstFrame() / kWindowFrames; k * kWindowFrames < last; ++k)
                windows.push_back(k);
        }
    return sortedUnique(std::move(windows));
}

Result<std::vector<int>> Session::setAdjustments(std::vector<MotionAdjustment> adjustments) {
    for (const MotionAdjustment& a : adjustments)
        LS_TRY(checkAdjustment(a, frameCount(), "adjustment"));
    std::vector<int> changed = adjustmentsChanged(adjustments);
    m_impl->adjustments = std::move(adjustments);
    m_impl->adjustedStale = true;
    return changed;
}

const MotionSequence& Session::decodedMotion() {
    return m_impl->generator->motion();
}

const MotionSequence& Session::motion() {
    Impl& s = *m_impl;
    const MotionSequence& decoded = s.generator->motion();
    if (s.adjustments.empty())
        return decoded;
    if (s.adjustedStale) {
        s.adjusted = decoded;
        applyAdjustments(s.adjusted, s.adjustments);
        s.adjustedStale = false;
    }
    return s.adjusted;
}

}  // namespace ls
