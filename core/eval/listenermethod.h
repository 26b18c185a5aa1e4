#pragma once

#include <string>

#include <Eigen/Core>

#include "core/base/result.h"
#include "core/motion/motionsequence.h"

namespace ls {

// One test input: the speaker side of a test sequence (what a listener model may look at).
struct EvalInput {
    int index = 0;                            // row of the test split
    const MotionSequence* speaker = nullptr;  // T x 56 speaker motion at 30 fps
    const Eigen::MatrixXf* mel = nullptr;     // 4T x 128 speaker log-mel features
};

// Anything that produces listener motion for a test input: the model, each baseline. The
// evaluation runner calls predict() once per input and sample.
class ListenerMethod {
public:
    virtual ~ListenerMethod() = default;
    // Row label in the tables ("Ours", "NN motion", ...).
    virtual std::string name() const = 0;
    // Whether different samples differ (the diversity metrics are reported for these only).
    virtual bool stochastic() const { return false; }
    // T x 56 listener motion (raw, denormalised units) for `input`; `sample` 0..N-1 selects the
    // draw of a stochastic method. Errors name the method and the input.
    virtual Result<MotionSequence> predict(const EvalInput& input, int sample) = 0;
};

}  // namespace ls
