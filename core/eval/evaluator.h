#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/base/progress.h"
#include "core/base/result.h"
#include "core/eval/listenermethod.h"
#include "core/metrics/bootstrap.h"
#include "core/motion/l2ldataset.h"

namespace ls {

// A per-frame 1-D signal of a motion sequence (lip curvature, nod).
using SeriesFunction = std::function<Result<std::vector<double>>(const MotionSequence&)>;

struct EvalOptions {
    int samples = 1;              // draws per input for stochastic methods (deterministic ones: 1)
    int bootstrap = 200;          // bootstrap resamples of the test sequences (0: no intervals)
    double level = 0.95;          // confidence level of the intervals and significance flags
    uint64_t seed = 1;            // bootstrap and k-means seed
    int maxLag = 60;              // TLCC lags 0..maxLag frames (the paper: 0..60, 2 s)
    int expressionClusters = 15;  // SI: k over the 50 expression coefficients
    int rotationClusters = 9;     // SI: k over the 3 rotation values
    int kmeansFrames = 10000;     // training frames the k-means is fitted on (a seeded subset)
    // The expression synchrony signal; empty: lip curvature of the built-in proxy head's
    // landmarks (core/face). The rotation signal is always the head pitch (nods).
    SeriesFunction lipCurvature;
    // Called with each sample's predictions of a method (one per test input, in test order)
    // before they are scored; an error stops that method's evaluation with it. For `listener-cli
    // eval --save-predictions`.
    std::function<Status(const std::string& method, int sample,
                         const std::vector<MotionSequence>& predictions)>
        onPredictions;
};

// Metric keys: "<block>.<metric>", block "expression" or "rotation", metric one of
//   l2 (sequence L2 to GT), fd, variation, si, pfd, pcc (listener-speaker PCC of the block's
//   synchrony signal: lip curvature / nod pitch), tlcc_peak (peak lag of the pooled TLCC, frames),
//   rpcc (|PCC(gt, speaker) - PCC(pred, speaker)|), tlcc_offset (mean |signed TLCC peak offset|,
//   frames), and for stochastic methods with several samples div_samples (mean pairwise squared
//   distance per value between the samples of one input) and div_speakers (the same between the
//   predictions for different inputs, per sample index).
// Values are raw (no unit scaling); reports scale FD / P-FD to the paper's units.
struct MethodScores {
    std::string name;
    bool stochastic = false;
    int samples = 1;
    double seconds = 0;  // prediction + scoring time
    std::map<std::string, Estimate> metrics;
    std::map<std::string, std::vector<double>> replicates;  // bootstrap replicates per metric
    // Per metric: differs significantly from the reference method (set by Evaluator::compare).
    std::map<std::string, bool> significant;
    std::vector<double> tlccExpression, tlccRotation;  // pooled TLCC curves, lags 0..maxLag
};

// Whether smaller is better for a metric key (l2, fd, pfd, rpcc, tlcc_offset) or closeness to
// the ground truth's value is (variation, si, pcc, tlcc_peak, div_*).
bool lowerIsBetter(const std::string& metricKey);

// One variant trained with several seeds, as one row: every metric's value and bootstrap
// replicates averaged over `seeds` (scored by one Evaluator, so their replicates are paired and
// the mean's interval and significance are those of the seed mean over resampled test
// sequences; the spread between seeds is not in them), the TLCC curves averaged, `significant`
// empty. A metric missing or NaN in one seed is NaN. Named `name`. Errors: no seeds, or seeds with
// different replicate counts (not scored by one Evaluator).
Result<MethodScores> meanOverSeeds(const std::string& name, const std::vector<MethodScores>& seeds,
                                   double level = 0.95);

// The evaluation runner: ground truth and clusters are prepared once from the splits, then each
// method is scored with the same bootstrap resamples (paired), so that differences between
// methods can be tested.
class Evaluator final {
public:
    ~Evaluator();
    Evaluator(Evaluator&&) noexcept;
    Evaluator& operator=(Evaluator&&) noexcept;

    // Fits the SI clusters on training frames, computes the ground truth's scores and the
    // training-set TLCC (for the Delayed Mirror lag). Errors: an empty split, mismatched frame
    // counts, a failing synchrony signal (named).
    static Result<Evaluator> create(std::shared_ptr<const L2LSplit> train,
                                    std::shared_ptr<const L2LSplit> test, EvalOptions options,
                                    Progress& progress = nullProgress());

    const EvalOptions& options() const;
    int testCount() const;
    const MethodScores& groundTruth() const;
    // Pooled speaker -> listener TLCC of the lip-curvature signal on the training split, and its
    // peak lag (the Delayed Mirror baseline's delay).
    const std::vector<double>& trainingTlcc() const;
    int trainingLag() const;
    // The test inputs (speaker motion and audio of each test sequence).
    EvalInput input(int i) const;

    // Predicts every test input (options().samples times if the method is stochastic) and scores
    // it. Errors from the method are passed on with its name; a prediction of the wrong length
    // or with NaN is a Shape / Value error. Cancellable.
    Result<MethodScores> evaluate(ListenerMethod& method, Progress& progress = nullProgress());

    // Sets other.significant[key] for every metric both have: the paired bootstrap interval of
    // the difference (of |value - GT| for closer-to-GT metrics) excludes zero.
    void compare(const MethodScores& reference, MethodScores& other) const;

private:
    struct Impl;
    explicit Evaluator(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> m_impl;
};

}  // namespace ls
