#include "core/eval/cuemethods.h"

#include <algorithm>
#include <cmath>

#include "core/base/rng.h"
#include "core/eval/plantedpolicy.h"
#include "core/model/codebook.h"
#include "core/model/generator.h"
#include "core/synth/conversation.h"

namespace ls {

namespace {

// `m` from frame `offset` on, looped to `frames` frames.
MotionSequence looped(const MotionSequence& m, int frames, int offset) {
    MotionSequence out(frames, m.fps());
    const int n = std::max(m.frames(), 1);
    for (int t = 0; t < frames; ++t)
        out.data().row(t) = m.data().row((offset + t) % n);
    return out;
}

}  // namespace

Result<CueMels> conversationMels(const std::vector<CueConversation>& conversations,
                                 const MelConfig& config, Progress& progress) {
    LS_TRY(config.validate("audio features"));
    const MelSpectrogram mel(config);
    auto out = std::make_shared<std::vector<Eigen::MatrixXf>>();
    for (size_t c = 0; c < conversations.size(); ++c) {
        const CueConversation& conv = conversations[c];
        progress.update(int64_t(c), int64_t(conversations.size()), "speaker audio features");
        if (progress.isCancelled())
            return makeError(ErrorCode::Cancelled, "audio features cancelled");
        if (conv.speakerAudio.samples.empty())
            return makeError(
                ErrorCode::NotFound,
                conv.id + ": no speaker audio" +
                    (conv.audioPath.empty() ? " (no speaker.wav in " + conv.folder + ")"
                                            : " loaded from " + conv.audioPath));
        const double seconds = conv.speakerAudio.durationSeconds();
        if (std::abs(seconds * conv.listener.fps() - conv.frames()) > conv.listener.fps())
            return makeError(ErrorCode::Mismatch, conv.audioPath + ": " + std::to_string(seconds) +
                                                      " s of audio, but the motion has " +
                                                      std::to_string(conv.frames()) + " frames");
        out->push_back(mel.computeForMotion(conv.speakerAudio, conv.frames()));  // 4F x 128
    }
    return CueMels(std::move(out));
}

CueMethod modelCueMethod(std::shared_ptr<const ModelBundle> bundle, CueConversations conversations,
                         CueMels mels, std::string label, uint64_t seed, int samples,
                         std::optional<SamplingParams> sampling) {
    CueMethod m;
    m.name = label;
    m.samples = std::max(samples, 1);
    m.listener = [bundle, conversations, mels, label, seed, sampling](
                     int c, int sample) -> Result<MotionSequence> {
        const CueConversation& conv = conversations->at(size_t(c));
        const MotionSequence* speaker = conv.speaker.empty() ? nullptr : &conv.speaker;
        const uint64_t s = mixSeed(mixSeed(seed, uint64_t(c)), uint64_t(sample) + 1);
        auto generator = Generator::create(bundle, mels->at(size_t(c)), speaker, s);
        if (!generator.ok())
            return generator.error();
        if (sampling)
            generator->setSampling(0, generator->windowCount(), *sampling);
        LS_TRY(generator->generate());
        return generator->motion().heldTo(conv.frames());
    };
    return m;
}

CueMethod roundTripCueMethod(std::shared_ptr<const ModelBundle> bundle,
                             CueConversations conversations) {
    CueMethod m;
    m.name = "VQ round trip";
    m.listener = [bundle, conversations](int c, int) -> Result<MotionSequence> {
        return roundTripPerformance(bundle, conversations->at(size_t(c)).listener);
    };
    return m;
}

Result<CueMethod> plantedPolicyCueMethod(CueConversations conversations,
                                         std::shared_ptr<const SynthConfig> config, uint64_t seed,
                                         int samples) {
    for (const CueConversation& conv : *conversations) {
        if (conv.frames() < 1)
            return makeError(ErrorCode::InvalidArgument, conv.id + ": no frames to redraw");
        if (std::abs(config->fps - conv.listener.fps()) > 1e-6)
            return makeError(ErrorCode::Mismatch,
                             "a synth config at " + std::to_string(config->fps) + " fps, but " +
                                 conv.id + " has " + std::to_string(conv.listener.fps()) + " fps");
    }
    CueMethod m;
    m.name = "Planted policy";
    m.samples = std::max(samples, 1);
    m.listener = [conversations, config, seed](int c, int sample) -> Result<MotionSequence> {
        const CueConversation& conv = conversations->at(size_t(c));
        return redrawListener(conv.events, *config, conv.frames(),
                              plantedPolicySeed(seed, c, sample));
    };
    return m;
}

CueMethod randomCueMethod(CueConversations conversations,
                          std::shared_ptr<const std::vector<MotionSequence>> pool, uint64_t seed,
                          int samples) {
    CueMethod m;
    m.name = "Random";
    m.samples = std::max(samples, 1);
    m.listener = [conversations, pool, seed](int c, int sample) -> Result<MotionSequence> {
        Rng rng(
            mixSeed(mixSeed(mixSeed(seed, 0x72616e646f6dull), uint64_t(c)), uint64_t(sample) + 1));
        const CueConversation& conv = conversations->at(size_t(c));
        const int frames = conv.frames();
        if (pool && !pool->empty()) {
            const auto& src = pool->at(size_t(rng.uniformInt(0, int64_t(pool->size()) - 1)));
            return looped(src, frames, 0);
        }
        const int n = int(conversations->size());
        if (n > 1) {
            int other = int(rng.uniformInt(0, n - 2));
            other += other >= c ? 1 : 0;
            return looped(conversations->at(size_t(other)).listener, frames, 0);
        }
        const int offset = int(rng.uniformInt(frames / 4, std::max(frames / 4, 3 * frames / 4)));
        return looped(conv.listener, frames, offset);
    };
    return m;
}

Result<MotionSequence> chunkedPrediction(ListenerMethod& method, const MotionSequence& speaker,
                                         const Eigen::MatrixXf* mel, int index, int sample,
                                         int window, int stride) {
    const int frames = speaker.frames();
    window = std::max(window, 1);
    stride = std::clamp(stride, 1, window);
    std::vector<int> starts;
    for (int s = 0; s + window < frames; s += stride)
        starts.push_back(s);
    starts.push_back(std::max(frames - window, 0));
    MotionMatrix acc = MotionMatrix::Zero(frames, kMotionDims);
    Eigen::VectorXd weight = Eigen::VectorXd::Zero(frames);
    for (int s : starts) {
        const int count = std::min(window, frames - s);
        const MotionSequence chunk = speaker.slice(s, count);
        Eigen::MatrixXf melChunk;
        EvalInput in;
        in.index = index;
        in.speaker = &chunk;
        if (mel) {
            melChunk = mel->middleRows(Eigen::Index(s) * kAudioPerMotionFrame,
                                       Eigen::Index(count) * kAudioPerMotionFrame);  // 4T x 128
            in.mel = &melChunk;
        }
        LS_ASSIGN_OR_RETURN(MotionSequence out, method.predict(in, sample));
        for (int t = 0; t < count && t < out.frames(); ++t) {
            // Triangular weights: overlapping windows cross-fade linearly.
            const double w = std::min(t + 1, count - t);
            acc.row(s + t) += float(w) * out.data().row(t);
            weight(s + t) += w;
        }
    }
    MotionSequence result(frames, speaker.fps());
    for (int t = 0; t < frames; ++t)
        result.data().row(t) = acc.row(t) / float(std::max(weight(t), 1e-12));
    return result;
}

Result<CueMethod> baselineCueMethod(const std::string& name, const BaselineContext& context,
                                    CueConversations conversations, CueMels mels, int samples) {
    if (name == "random")
        return makeError(ErrorCode::InvalidArgument,
                         "baseline random: use randomCueMethod for whole conversations");
    const bool needsAudio = name == "nn_audio" || name == "random_walk";
    if (needsAudio && !mels)
        return makeError(ErrorCode::NotFound,
                         "baseline " + name + ": needs the speakers' audio features");
    LS_ASSIGN_OR_RETURN(std::unique_ptr<ListenerMethod> made, makeBaseline(name, context));
    std::shared_ptr<ListenerMethod> method(std::move(made));
    const bool chunked = name == "nn_motion" || name == "nn_audio";
    const int window = context.train ? context.train->frames : 64;
    CueMethod m;
    m.name = method->name();
    m.samples = method->stochastic() ? std::max(samples, 1) : 1;
    m.listener = [method, conversations, mels, chunked, window, name](
                     int c, int sample) -> Result<MotionSequence> {
        const CueConversation& conv = conversations->at(size_t(c));
        if (conv.speaker.empty())
            return makeError(ErrorCode::NotFound,
                             "baseline " + name + ": " + conv.id + " has no speaker motion");
        const Eigen::MatrixXf* mel = mels ? &mels->at(size_t(c)) : nullptr;
        if (chunked)
            return chunkedPrediction(*method, conv.speaker, mel, c, sample, window, window / 2);
        EvalInput in;
        in.index = c;
        in.speaker = &conv.speaker;
        in.mel = mel;
        LS_ASSIGN_OR_RETURN(MotionSequence out, method->predict(in, sample));
        return out.heldTo(conv.frames());
    };
    return m;
}

}  // namespace ls
