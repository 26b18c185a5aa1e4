#include "core/inspect/codesteering.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/inspect/codesummary.h"

namespace ls {

namespace {

double median(std::vector<double> v) {
    if (v.empty())
        return 0.0;
    const size_t mid = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(mid), v.end());
    return v[mid];
}

// Robust z-scores of `x`, clipped to [-3, 3].
std::vector<double> robustZ(const std::vector<double>& x) {
    const double m = median(x);
    std::vector<double> dev(x.size());
    for (size_t i = 0; i < x.size(); ++i)
        dev[i] = std::abs(x[i] - m);
    double scale = 1.4826 * median(dev);
    if (!(scale > 1e-12)) {
        double sd = 0;
        for (double d : dev)
            sd += d * d;
        scale = std::sqrt(sd / double(std::max<size_t>(x.size(), 1)));
    }
    std::vector<double> z(x.size(), 0.0);
    if (scale > 1e-12)
        for (size_t i = 0; i < x.size(); ++i)
            z[i] = std::clamp((x[i] - m) / scale, -3.0, 3.0);
    return z;
}

}  // namespace

Result<SteeringScores> codeSteeringScores(const ModelBundle& bundle) {
    if (bundle.config().predictor.noVq)
        return makeError(ErrorCode::Unsupported,
                         bundle.id() +
                             ": steering needs a codebook; this model predicts motion "
                             "directly");
    const int k = bundle.config().vq.codebookSize;
    LS_ASSIGN_OR_RETURN(std::vector<MotionSequence> normalised, decodeCodeSnippets(bundle));
    const int span = bundle.config().vq.spanFrames;
    // Per code: the mean pose (normalised), the own motion, and raw means of pitch, smile, brow.
    const size_t n = static_cast<size_t>(k);
    std::vector<Eigen::Matrix<double, 1, kMotionDims>> pose(n);
    std::vector<double> pitch(n), smile(n), brow(n), motion(n);
    for (int c = 0; c < k; ++c) {
        const MotionMatrix norm = normalised[size_t(c)].data().topRows(span);
        MotionMatrix raw = norm;
        bundle.listenerStats().denormalize(raw);
        pose[size_t(c)] = norm.cast<double>().colwise().mean();
        pitch[size_t(c)] = raw.col(kRotationOffset).cast<double>().mean();
        smile[size_t(c)] = raw.col(1).cast<double>().mean();
        brow[size_t(c)] = raw.col(2).cast<double>().mean();
        motion[size_t(c)] =
            (norm.cast<double>().rowwise() - pose[size_t(c)]).rowwise().norm().mean();
    }
    Eigen::Matrix<double, 1, kMotionDims> middle;
    for (int col = 0; col < kMotionDims; ++col) {
        std::vector<double> v(n);
        for (int c = 0; c < k; ++c)
            v[size_t(c)] = pose[size_t(c)](col);
        middle(col) = median(v);
    }
    std::vector<double> calm(n);
    for (int c = 0; c < k; ++c)
        calm[size_t(c)] = -((pose[size_t(c)] - middle).norm() + motion[size_t(c)]);
    const std::vector<double> zPitch = robustZ(pitch), zSmile = robustZ(smile),
                              zBrow = robustZ(brow), zCalm = robustZ(calm);
    SteeringScores scores(n);
    for (int c = 0; c < k; ++c)
        scores[size_t(c)] = {float(zPitch[size_t(c)]), float(zSmile[size_t(c)]),
                             float(zBrow[size_t(c)]), float(zCalm[size_t(c)])};
    return scores;
}

Result<std::array<double, kIntents>> parseSteering(const std::string& text) {
    std::array<double, kIntents> out{};
    std::stringstream parts(text);
    std::string part;
    while (std::getline(parts, part, ',')) {
        if (part.empty())
            continue;
        const size_t eq = part.find('=');
        const std::string name = part.substr(0, eq);
        const int intent = intentFromName(name);
        if (eq == std::string::npos || intent < 0)
            return makeError(ErrorCode::Value,
                             "--steer: '" + part +
                                 "': expected intent=strength with intent nod, smile, brow or "
                                 "calm");
        char* end = nullptr;
        const std::string value = part.substr(eq + 1);
        const double v = std::strtod(value.c_str(), &end);
        if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(v) ||
            std::abs(v) > kMaxSteer)
            return makeError(ErrorCode::Value,
                             "--steer: '" + part + "': the strength must be a number in [-3, 3]");
        out[size_t(intent)] = v;
    }
    return out;
}

}  // namespace ls
