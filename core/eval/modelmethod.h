#pragma once

#include <memory>
#include <optional>
#include <string>

#include "core/eval/listenermethod.h"
#include "core/model/modelbundle.h"

namespace ls {

// The listener model as an evaluation method: Generator over the whole test sequence from no
// listener past (every window sampled with the bundle's sampling, or `sampling` when given),
// seeded by (seed, input, sample), decoded to raw motion. Stochastic.
class ModelMethod final : public ListenerMethod {
public:
    ModelMethod(std::shared_ptr<const ModelBundle> bundle, std::string label, uint64_t seed,
                std::optional<SamplingParams> sampling = std::nullopt);
    std::string name() const override { return m_label; }
    bool stochastic() const override { return true; }
    Result<MotionSequence> predict(const EvalInput& input, int sample) override;
    const ModelBundle& bundle() const { return *m_bundle; }

private:
    std::shared_ptr<const ModelBundle> m_bundle;
    std::string m_label;
    uint64_t m_seed;
    std::optional<SamplingParams> m_sampling;
};

}  // namespace ls
