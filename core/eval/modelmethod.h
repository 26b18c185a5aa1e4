#pragma once

#include <memory>
#include <string>

#include "core/eval/listenermethod.h"
#include "core/model/modelbundle.h"

namespace ls {

// The listener model as an evaluation method: Generator over the whole test sequence from no
// listener past (every window sampled, temperature/top-p from the bundle's config), seeded by
// (seed, input, sample), decoded to raw motion. Stochastic.
class ModelMethod final : public ListenerMethod {
public:
    ModelMethod(std::shared_ptr<const ModelBundle> bundle, std::string label, uint64_t seed);
    std::string name() const override { return m_label; }
    bool stochastic() const override { return true; }
    Result<MotionSequence> predict(const EvalInput& input, int sample) override;
    const ModelBundle& bundle() const { return *m_bundle; }

private:
    std::shared_ptr<const ModelBundle> m_bundle;
    std::string m_label;
    uint64_t m_seed;
};

}  // namespace ls
