#include "core/eval/modelmethod.h"

#include "core/base/rng.h"
#include "core/model/generator.h"

namespace ls {

ModelMethod::ModelMethod(std::shared_ptr<const ModelBundle> bundle, std::string label,
                         uint64_t seed, std::optional<SamplingParams> sampling)
    : m_bundle(std::move(bundle)),
      m_label(std::move(label)),
      m_seed(seed),
      m_sampling(std::move(sampling)) {}

Result<MotionSequence> ModelMethod::predict(const EvalInput& input, int sample) {
    if (!input.mel || !input.speaker)
        return makeError(ErrorCode::InvalidArgument, m_label + ": input without audio or motion");
    const uint64_t seed = mixSeed(mixSeed(m_seed, uint64_t(input.index)), uint64_t(sample) + 1);
    auto generator = Generator::create(m_bundle, *input.mel, input.speaker, seed);
    if (!generator.ok())
        return makeError(generator.error().code, m_label + " on test sequence " +
                                                     std::to_string(input.index) + ": " +
                                                     generator.error().message);
    if (m_sampling)
        generator->setSampling(0, generator->windowCount(), *m_sampling);
    LS_TRY(generator->generate());
    MotionSequence out = generator->motion();
    if (out.frames() != input.speaker->frames())
        out = out.slice(0, input.speaker->frames());
    return out;
}

}  // namespace ls
