#include "core/eval/evaluator.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/base/rng.h"
#include "core/eval/baselines.h"
#include "core/face/facemeasures.h"
#include "core/face/proxyhead.h"
#include "core/metrics/frechet.h"
#include "core/metrics/kmeans.h"
#include "core/metrics/sequencemetrics.h"
#include "core/metrics/synchrony.h"

namespace ls {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kBlocks = 2;
const char* const kBlockNames[kBlocks] = {"expression", "rotation"};
constexpr int kBlockOffset[kBlocks] = {0, kRotationOffset};
constexpr int kBlockDims[kBlocks] = {kExpressionDims, 3};

// Frames x dims of one block, flattened row-major into `row` of `out`.
void putBlock(const MotionSequence& m, int block, SampleMatrix& out, Eigen::Index row,
              Eigen::Index column = 0) {
    const int d = kBlockDims[block], off = kBlockOffset[block];
    for (int t = 0; t < m.frames(); ++t)
        for (int c = 0; c < d; ++c)
            out(row, column + Eigen::Index(t) * d + c) = m.data()(t, off + c);
}

SampleMatrix blockFrames(const MotionSequence& m, int block) {
    SampleMatrix out(m.frames(), kBlockDims[block]);
    for (int t = 0; t < m.frames(); ++t)
        for (int c = 0; c < kBlockDims[block]; ++c)
            out(t, c) = m.data()(t, kBlockOffset[block] + c);
    return out;
}

bool isConstant(const std::vector<double>& v) {
    if (v.empty())
        return true;
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return *hi - *lo < 1e-9;
}

// Per-sequence sufficient statistics of the pairs (leader[t], follower[t + lag]) after centring
// each series on its own mean, for every lag: weighted sums give the pooled TLCC of any resample.
struct LagSums {
    double n = 0, x = 0, y = 0, xx = 0, yy = 0, xy = 0;
};

std::vector<LagSums> lagSums(std::vector<double> a, std::vector<double> b, int maxLag) {
    const size_t len = std::min(a.size(), b.size());
    a.resize(len);
    b.resize(len);
    double ma = 0, mb = 0;
    for (size_t t = 0; t < len; ++t) {
        ma += a[t];
        mb += b[t];
    }
    if (len) {
        ma /= double(len);
        mb /= double(len);
    }
    std::vector<LagSums> out(size_t(maxLag + 1));
    for (int lag = 0; lag <= maxLag; ++lag) {
        LagSums& s = out[size_t(lag)];
        for (size_t t = 0; t + size_t(lag) < len; ++t) {
            const double x = a[t] - ma, y = b[t + size_t(lag)] - mb;
            s.n += 1;
            s.x += x;
            s.y += y;
            s.xx += x * x;
            s.yy += y * y;
            s.xy += x * y;
        }
    }
    return out;
}

std::vector<double> pooledCurve(const std::vector<std::vector<LagSums>>& sums,
                                const std::vector<double>& w, int maxLag) {
    std::vector<double> curve(size_t(maxLag + 1), 0.0);
    for (int lag = 0; lag <= maxLag; ++lag) {
        LagSums t;
        for (size_t i = 0; i < sums.size(); ++i) {
            const double wi = w[i];
            if (wi <= 0)
                continue;
            const LagSums& s = sums[i][size_t(lag)];
            t.n += wi * s.n;
            t.x += wi * s.x;
            t.y += wi * s.y;
            t.xx += wi * s.xx;
            t.yy += wi * s.yy;
            t.xy += wi * s.xy;
        }
        if (t.n < 2)
            continue;
        const double cxx = t.xx - t.x * t.x / t.n, cyy = t.yy - t.y * t.y / t.n,
                     cxy = t.xy - t.x * t.y / t.n;
        if (cxx > 1e-300 && cyy > 1e-300)
            curve[size_t(lag)] = cxy / std::sqrt(cxx * cyy);
    }
    return curve;
}

// Weighted mean pairwise squared distance per value of the rows (multiplicities w).
double weightedPairwise(const SampleMatrix& x, const std::vector<double>& w) {
    double n = 0;
    Eigen::RowVectorXd mean = Eigen::RowVectorXd::Zero(x.cols());
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
        n += w[size_t(i)];
        mean += w[size_t(i)] * x.row(i);
    }
    if (n < 2 || x.cols() == 0)
        return kNaN;
    mean /= n;
    double s = 0;
    for (Eigen::Index i = 0; i < x.rows(); ++i)
        if (w[size_t(i)] > 0)
            s += w[size_t(i)] * (x.row(i) - mean).squaredNorm();
    return 2.0 / (n - 1) * s / double(x.cols());
}

struct Scored {
    double value = kNaN;
    std::vector<double> replicates;
};
using ScoreMap = std::map<std::string, Scored>;

}  // namespace

bool lowerIsBetter(const std::string& key) {
    const std::string metric = key.substr(key.find('.') + 1);
    return metric == "l2" || metric == "fd" || metric == "pfd" || metric == "rpcc" ||
           metric == "tlcc_offset";
}

Result<MethodScores> meanOverSeeds(const std::string& name, const std::vector<MethodScores>& seeds,
                                   double level) {
    if (seeds.empty())
        return makeError(ErrorCode::InvalidArgument, name + ": no seeds to average");
    MethodScores mean;
    mean.name = name;
    mean.samples = seeds.front().samples;
    const double n = double(seeds.size());
    auto averageCurve = [&](std::vector<double> MethodScores::*curve) {
        std::vector<double> out = seeds.front().*curve;
        for (size_t s = 1; s < seeds.size(); ++s) {
            const std::vector<double>& c = seeds[s].*curve;
            if (c.size() != out.size())
                return std::vector<double>();
            for (size_t i = 0; i < out.size(); ++i)
                out[i] += c[i];
        }
        for (double& v : out)
            v /= n;
        return out;
    };
    for (const MethodScores& s : seeds) {
        mean.stochastic = mean.stochastic || s.stochastic;
        mean.seconds += s.seconds;
    }
    mean.tlccExpression = averageCurve(&MethodScores::tlccExpression);
    mean.tlccRotation = averageCurve(&MethodScores::tlccRotation);
    for (const auto& [key, first] : seeds.front().metrics) {
        double value = 0;
        for (const MethodScores& s : seeds) {
            const auto it = s.metrics.find(key);
            value += it == s.metrics.end() ? kNaN : it->second.value;
        }
        value /= n;
        const auto firstReps = seeds.front().replicates.find(key);
        std::vector<double> reps;
        if (firstReps != seeds.front().replicates.end()) {
            reps.assign(firstReps->second.size(), 0.0);
            for (const MethodScores& s : seeds) {
                const auto it = s.replicates.find(key);
                if (it == s.replicates.end() || it->second.size() != reps.size())
                    return makeError(ErrorCode::Mismatch,
                                     name + ": the seeds' bootstrap replicates of " + key +
                                         " differ in number (not scored by one evaluation)");
                for (size_t r = 0; r < reps.size(); ++r)
                    reps[r] += it->second[r] / n;
            }
        }
        mean.metrics[key] =
            reps.empty() ? Estimate{value, kNaN, kNaN} : Bootstrap::interval(value, reps, level);
        if (!reps.empty())
            mean.replicates[key] = std::move(reps);
    }
    return mean;
}

struct Evaluator::Impl {
    std::shared_ptr<const L2LSplit> train, test;
    EvalOptions options;
    SeriesFunction lip;
    int frames = 0, count = 0;
    std::unique_ptr<Bootstrap> bootstrap;
    std::vector<KMeans> clusters;
    std::vector<MotionSequence> speakers, listeners;
    std::vector<Eigen::MatrixXf> mels;
    std::array<SampleMatrix, kBlocks> gtBlock, gtPair;
    std::array<std::vector<std::vector<double>>, kBlocks> speakerSeries, gtSeries;
    std::array<std::vector<double>, kBlocks> gtPcc;
    MethodScores gt;
    std::vector<double> trainTlcc;
    int trainLag = 0;

    Result<std::vector<double>> series(const MotionSequence& m, int block) const {
        if (block == 1)
            return nodSeries(m);
        return lip(m);
    }

    std::vector<double> weightsAll() const { return std::vector<double>(size_t(count), 1.0); }
    int resamples() const { return bootstrap ? bootstrap->resamples() : 0; }

    // Per-sequence mean metric: value and replicates.
    Scored meanOf(const std::vector<double>& perSequence) const {
        Scored s;
        s.value = finiteMean(perSequence);
        for (int r = 0; r < resamples(); ++r)
            s.replicates.push_back(weightedMean(perSequence, bootstrap->weights(r)));
        return s;
    }

    // Every per-set metric of one prediction set (one sample of every input).
    Result<ScoreMap> scoreSet(const std::vector<MotionSequence>& preds, bool isGroundTruth) const {
        ScoreMap out;
        const int offsetLag = std::min(options.maxLag, frames / 2);
        for (int b = 0; b < kBlocks; ++b) {
            const std::string p = std::string(kBlockNames[b]) + ".";
            const int d = kBlockDims[b];
            SampleMatrix predBlock(count, Eigen::Index(frames) * d);
            SampleMatrix predPair(count, Eigen::Index(frames) * d * 2);
            const size_t n = static_cast<size_t>(count);
            std::vector<double> l2(n), variation(n), pcc(n), rpcc(n), offset(n);
            std::vector<std::vector<double>> hist(n);
            std::vector<std::vector<LagSums>> sums(n);
            for (int i = 0; i < count; ++i) {
                const MotionSequence& m = preds[size_t(i)];
                putBlock(m, b, predBlock, i);
                predPair.row(i).head(predBlock.cols()) = predBlock.row(i);
                predPair.row(i).tail(predBlock.cols()) =
                    gtPair[size_t(b)].row(i).tail(predBlock.cols());
                const SampleMatrix frameRows = blockFrames(m, b);
                l2[size_t(i)] = (predBlock.row(i) - gtBlock[size_t(b)].row(i)).norm();
                variation[size_t(i)] = sequenceVariation(frameRows);
                accumulateHistogram(clusters[size_t(b)].assign(frameRows), clusters[size_t(b)].k(),
                                    1.0, hist[size_t(i)]);
                std::vector<double> sig;
                if (isGroundTruth) {
                    sig = gtSeries[size_t(b)][size_t(i)];
                } else {
                    auto s = series(m, b);
                    if (!s.ok())
                        return s.error();
                    sig = std::move(*s);
                }
                const std::vector<double>& spk = speakerSeries[size_t(b)][size_t(i)];
                pcc[size_t(i)] = isConstant(sig) ? kNaN : pearson(spk, sig);
                rpcc[size_t(i)] = std::fabs(gtPcc[size_t(b)][size_t(i)] - pcc[size_t(i)]);
                offset[size_t(i)] =
                    isConstant(sig) ? kNaN : std::abs(tlccOffset(spk, sig, offsetLag, 16));
                sums[size_t(i)] = lagSums(spk, sig, options.maxLag);
            }
            out[p + "variation"] = meanOf(variation);
            out[p + "pcc"] = meanOf(pcc);
            out[p + "tlcc_offset"] = meanOf(offset);
            {
                const int k = clusters[size_t(b)].k();
                auto si = [&](const std::vector<double>& w) {
                    std::vector<double> h(size_t(k), 0.0);
                    for (int i = 0; i < count; ++i)
                        for (int c = 0; c < k; ++c)
                            h[size_t(c)] += w[size_t(i)] * hist[size_t(i)][size_t(c)];
                    return shannonIndex(h);
                };
                Scored s;
                s.value = si(weightsAll());
                for (int r = 0; r < resamples(); ++r)
                    s.replicates.push_back(si(bootstrap->weights(r)));
                out[p + "si"] = s;
            }
            {
                // A curve without any correlation (constant predictions) has no peak.
                auto peak = [](const std::vector<double>& c) {
                    const bool flat =
                        std::all_of(c.begin(), c.end(), [](double v) { return v == 0; });
                    return flat ? kNaN : double(peakLag(c));
                };
                Scored s;
                const std::vector<double> curve = pooledCurve(sums, weightsAll(), options.maxLag);
                s.value = peak(curve);
                for (int r = 0; r < resamples(); ++r)
                    s.replicates.push_back(
                        peak(pooledCurve(sums, bootstrap->weights(r), options.maxLag)));
                out[p + "tlcc_peak"] = s;
                out[p + "tlcc_curve"].replicates = curve;  // carried, not a metric
            }
            if (isGroundTruth)
                continue;
            out[p + "l2"] = meanOf(l2);
            out[p + "rpcc"] = meanOf(rpcc);
            for (const char* which : {"fd", "pfd"}) {
                const bool pair = std::string(which) == "pfd";
                const FrechetResampler fr(pair ? predPair : predBlock,
                                          pair ? gtPair[size_t(b)] : gtBlock[size_t(b)]);
                Scored s;
                s.value = fr.distance();
                for (int r = 0; r < resamples(); ++r)
                    s.replicates.push_back(
                        fr.distance(bootstrap->weights(r), bootstrap->weights(r)));
                out[p + which] = s;
            }
        }
        return out;
    }
};

Evaluator::Evaluator(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
Evaluator::~Evaluator() = default;
Evaluator::Evaluator(Evaluator&&) noexcept = default;
Evaluator& Evaluator::operator=(Evaluator&&) noexcept = default;

const EvalOptions& Evaluator::options() const {
    return m_impl->options;
}
int Evaluator::testCount() const {
    return m_impl->count;
}
const MethodScores& Evaluator::groundTruth() const {
    return m_impl->gt;
}
const std::vector<double>& Evaluator::trainingTlcc() const {
    return m_impl->trainTlcc;
}
int Evaluator::trainingLag() const {
    return m_impl->trainLag;
}
EvalInput Evaluator::input(int i) const {
    EvalInput in;
    in.index = i;
    in.speaker = &m_impl->speakers.at(size_t(i));
    in.mel = &m_impl->mels.at(size_t(i));
    return in;
}

Result<Evaluator> Evaluator::create(std::shared_ptr<const L2LSplit> train,
                                    std::shared_ptr<const L2LSplit> test, EvalOptions options,
                                    Progress& progress) {
    if (!train || train->count < 1)
        return makeError(ErrorCode::Value, "evaluation: the training split is empty");
    if (!test || test->count < 2)
        return makeError(ErrorCode::Value,
                         "evaluation: the test split needs at least 2 sequences (FD needs a "
                         "covariance)");
    if (train->frames != test->frames)
        return makeError(ErrorCode::Mismatch,
                         "evaluation: training sequences have " + std::to_string(train->frames) +
                             " frames, test sequences " + std::to_string(test->frames));
    if (test->audio.size() !=
        size_t(test->count) * size_t(test->frames) * kAudioPerMotionFrame * kMelBins)
        return makeError(ErrorCode::NotFound, "evaluation: the test split was read without audio");
    auto impl = std::make_unique<Impl>();
    impl->train = train;
    impl->test = test;
    impl->options = options;
    impl->options.samples = std::max(1, options.samples);
    impl->options.maxLag = std::clamp(options.maxLag, 0, test->frames - 2);
    impl->frames = test->frames;
    impl->count = test->count;
    if (options.lipCurvature) {
        impl->lip = options.lipCurvature;
    } else {
        auto head = std::make_shared<ProxyHead>();
        impl->lip = [head](const MotionSequence& m) { return lipCurvatureSeries(*head, m); };
    }
    if (options.bootstrap > 0)
        impl->bootstrap = std::make_unique<Bootstrap>(test->count, options.bootstrap, options.seed);

    // SI clusters on (a seeded subset of) the training frames.
    const int trainFrames = train->count * train->frames;
    std::vector<int> rows(static_cast<size_t>(trainFrames));
    for (int i = 0; i < trainFrames; ++i)
        rows[size_t(i)] = i;
    if (options.kmeansFrames > 0 && trainFrames > options.kmeansFrames) {
        Rng rng(mixSeed(options.seed, 0x4b4du));
        for (int i = trainFrames - 1; i > 0; --i)
            std::swap(rows[size_t(i)], rows[size_t(rng.uniformInt(0, i))]);
        rows.resize(size_t(options.kmeansFrames));
        std::sort(rows.begin(), rows.end());
    }
    for (int b = 0; b < kBlocks; ++b) {
        progress.update(b, kBlocks + 2, "fitting SI clusters");
        SampleMatrix pts(Eigen::Index(rows.size()), kBlockDims[b]);
        for (size_t r = 0; r < rows.size(); ++r)
            for (int c = 0; c < kBlockDims[b]; ++c)
                pts(Eigen::Index(r), c) =
                    train->listener[size_t(rows[r]) * kMotionDims + size_t(kBlockOffset[b] + c)];
        KMeans::Options ko;
        ko.seed = mixSeed(options.seed, uint64_t(b));
        ko.restarts = 2;
        ko.maxIterations = 60;
        auto km =
            KMeans::fit(pts, b == 0 ? options.expressionClusters : options.rotationClusters, ko);
        if (!km.ok())
            return makeError(km.error().code, std::string("SI clusters (") + kBlockNames[b] +
                                                  "): " + km.error().message);
        impl->clusters.push_back(std::move(*km));
    }

    // Test inputs and ground truth.
    const int melRows = test->frames * kAudioPerMotionFrame;
    for (int i = 0; i < test->count; ++i) {
        impl->speakers.push_back(test->speakerSequence(i));
        impl->listeners.push_back(test->listenerSequence(i));
        Eigen::MatrixXf mel(melRows, kMelBins);
        for (int r = 0; r < melRows; ++r)
            for (int c = 0; c < kMelBins; ++c)
                mel(r, c) = test->audio[(size_t(i) * melRows + size_t(r)) * kMelBins + size_t(c)];
        impl->mels.push_back(std::move(mel));
    }
    progress.update(kBlocks, kBlocks + 2, "ground truth signals");
    for (int b = 0; b < kBlocks; ++b) {
        const Eigen::Index width = Eigen::Index(test->frames) * kBlockDims[b];
        impl->gtBlock[size_t(b)].resize(test->count, width);
        impl->gtPair[size_t(b)].resize(test->count, 2 * width);
        for (int i = 0; i < test->count; ++i) {
            putBlock(impl->listeners[size_t(i)], b, impl->gtBlock[size_t(b)], i);
            putBlock(impl->listeners[size_t(i)], b, impl->gtPair[size_t(b)], i);
            putBlock(impl->speakers[size_t(i)], b, impl->gtPair[size_t(b)], i, width);
            auto spk = impl->series(impl->speakers[size_t(i)], b);
            auto lis = impl->series(impl->listeners[size_t(i)], b);
            if (!spk.ok() || !lis.ok())
                return makeError((!spk.ok() ? spk : lis).error().code,
                                 "synchrony signal of test sequence " + std::to_string(i) + ": " +
                                     (!spk.ok() ? spk : lis).error().message);
            impl->gtPcc[size_t(b)].push_back(isConstant(*lis) ? kNaN : pearson(*spk, *lis));
            impl->speakerSeries[size_t(b)].push_back(std::move(*spk));
            impl->gtSeries[size_t(b)].push_back(std::move(*lis));
        }
    }
    {
        LS_ASSIGN_OR_RETURN(ScoreMap gt, impl->scoreSet(impl->listeners, true));
        impl->gt.name = "GT";
        for (auto& [key, s] : gt) {
            if (key.find("tlcc_curve") != std::string::npos)
                continue;
            impl->gt.metrics[key] = Bootstrap::interval(s.value, s.replicates, options.level);
            impl->gt.replicates[key] = s.replicates;
        }
        impl->gt.tlccExpression = gt["expression.tlcc_curve"].replicates;
        impl->gt.tlccRotation = gt["rotation.tlcc_curve"].replicates;
    }

    // Training-set TLCC of the lip signal: the Delayed Mirror's delay.
    progress.update(kBlocks + 1, kBlocks + 2, "training-set TLCC");
    LS_ASSIGN_OR_RETURN(impl->trainTlcc,
                        trainingSynchronyTlcc(*train, impl->lip, impl->options.maxLag, progress));
    impl->trainLag = std::max(0, peakLag(impl->trainTlcc));
    progress.update(kBlocks + 2, kBlocks + 2, "prepared");
    return Evaluator(std::move(impl));
}

Result<MethodScores> Evaluator::evaluate(ListenerMethod& method, Progress& progress) {
    Impl& im = *m_impl;
    const auto start = std::chrono::steady_clock::now();
    MethodScores out;
    out.name = method.name();
    out.stochastic = method.stochastic();
    out.samples = out.stochastic ? im.options.samples : 1;
    std::vector<std::vector<MotionSequence>> preds(size_t(out.samples));
    std::vector<ScoreMap> perSample;
    const int total = out.samples * im.count;
    for (int s = 0; s < out.samples; ++s) {
        for (int i = 0; i < im.count; ++i) {
            progress.update(s * im.count + i, total, method.name());
            if (progress.isCancelled())
                return makeError(ErrorCode::Cancelled, "evaluation cancelled");
            LS_ASSIGN_OR_RETURN(MotionSequence m, method.predict(input(i), s));
            if (m.frames() != im.frames)
                return makeError(ErrorCode::Shape,
                                 method.name() + " predicted " + std::to_string(m.frames()) +
                                     " frames for test sequence " + std::to_string(i) +
                                     ", expected " + std::to_string(im.frames));
            LS_TRY(m.checkFinite(method.name() + " on test sequence " + std::to_string(i)));
            preds[size_t(s)].push_back(std::move(m));
        }
        if (im.options.onPredictions)
            LS_TRY(im.options.onPredictions(method.name(), s, preds[size_t(s)]));
        LS_ASSIGN_OR_RETURN(ScoreMap scored, im.scoreSet(preds[size_t(s)], false));
        perSample.push_back(std::move(scored));
    }
    progress.update(total, total, method.name());
    // Means over the sample sets, replicate by replicate.
    for (const auto& [key, first] : perSample.front()) {
        Scored mean;
        mean.value = 0;
        mean.replicates.assign(first.replicates.size(), 0.0);
        for (const ScoreMap& m : perSample) {
            const Scored& s = m.at(key);
            mean.value += s.value / double(perSample.size());
            for (size_t r = 0; r < s.replicates.size(); ++r)
                mean.replicates[r] += s.replicates[r] / double(perSample.size());
        }
        if (key.find("tlcc_curve") != std::string::npos) {
            (key.rfind("expression", 0) == 0 ? out.tlccExpression : out.tlccRotation) =
                mean.replicates;
            continue;
        }
        out.metrics[key] = Bootstrap::interval(mean.value, mean.replicates, im.options.level);
        out.replicates[key] = std::move(mean.replicates);
    }
    // Diversity across samples and across speakers.
    if (out.stochastic && out.samples > 1) {
        for (int b = 0; b < kBlocks; ++b) {
            const std::string p = std::string(kBlockNames[b]) + ".";
            const Eigen::Index width = Eigen::Index(im.frames) * kBlockDims[b];
            std::vector<double> perInput(static_cast<size_t>(im.count));
            for (int i = 0; i < im.count; ++i) {
                SampleMatrix set(out.samples, width);
                for (int s = 0; s < out.samples; ++s)
                    putBlock(preds[size_t(s)][size_t(i)], b, set, s);
                perInput[size_t(i)] = meanPairwiseDistance(set);
            }
            const Scored across = im.meanOf(perInput);
            out.metrics[p + "div_samples"] =
                Bootstrap::interval(across.value, across.replicates, im.options.level);
            out.replicates[p + "div_samples"] = across.replicates;
            Scored speakers;
            speakers.value = 0;
            speakers.replicates.assign(size_t(im.resamples()), 0.0);
            for (int s = 0; s < out.samples; ++s) {
                SampleMatrix set(im.count, width);
                for (int i = 0; i < im.count; ++i)
                    putBlock(preds[size_t(s)][size_t(i)], b, set, i);
                speakers.value += weightedPairwise(set, im.weightsAll()) / out.samples;
                for (int r = 0; r < im.resamples(); ++r)
                    speakers.replicates[size_t(r)] +=
                        weightedPairwise(set, im.bootstrap->weights(r)) / out.samples;
            }
            out.metrics[p + "div_speakers"] =
                Bootstrap::interval(speakers.value, speakers.replicates, im.options.level);
            out.replicates[p + "div_speakers"] = speakers.replicates;
        }
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

void Evaluator::compare(const MethodScores& reference, MethodScores& other) const {
    const MethodScores& gt = m_impl->gt;
    for (const auto& [key, rep] : other.replicates) {
        const auto ref = reference.replicates.find(key);
        if (ref == reference.replicates.end() || rep.empty())
            continue;
        const auto g = gt.replicates.find(key);
        if (lowerIsBetter(key) || g == gt.replicates.end()) {
            other.significant[key] =
                Bootstrap::significantDifference(rep, ref->second, m_impl->options.level);
            continue;
        }
        std::vector<double> a, b;
        for (size_t r = 0; r < rep.size() && r < ref->second.size() && r < g->second.size(); ++r) {
            a.push_back(std::fabs(rep[r] - g->second[r]));
            b.push_back(std::fabs(ref->second[r] - g->second[r]));
        }
        other.significant[key] = Bootstrap::significantDifference(a, b, m_impl->options.level);
    }
}

}  // namespace ls
