#include "core/motion/normstats.h"

#include <cmath>

#include "core/base/npz.h"
#include "core/motion/motionsequence.h"

namespace ls {

NormStats NormStats::compute(const std::vector<float>& rows, int dims, float minStd) {
    NormStats s;
    const size_t n = dims > 0 ? rows.size() / size_t(dims) : 0;
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(dims), sumSq = Eigen::VectorXd::Zero(dims);
    // Two-pass in double: the mean first, then squared deviations, for accuracy on long data.
    for (size_t r = 0; r < n; ++r)
        for (int d = 0; d < dims; ++d)
            sum[d] += rows[r * size_t(dims) + size_t(d)];
    const Eigen::VectorXd mean = n ? Eigen::VectorXd(sum / double(n)) : Eigen::VectorXd(sum);
    for (size_t r = 0; r < n; ++r)
        for (int d = 0; d < dims; ++d) {
            const double dev = rows[r * size_t(dims) + size_t(d)] - mean[d];
            sumSq[d] += dev * dev;
        }
    s.mean = mean.cast<float>();
    s.std.resize(dims);
    for (int d = 0; d < dims; ++d)
        s.std[d] = std::max(minStd, float(n ? std::sqrt(sumSq[d] / double(n)) : 1.0));
    return s;
}

NormStats NormStats::identity(int dims) {
    return NormStats{Eigen::VectorXf::Zero(dims), Eigen::VectorXf::Ones(dims)};
}

void NormStats::normalize(std::vector<float>& rows) const {
    const size_t d = size_t(dims());
    for (size_t i = 0; i < rows.size(); ++i)
        rows[i] = (rows[i] - mean[i % d]) / std[i % d];
}

void NormStats::denormalize(std::vector<float>& rows) const {
    const size_t d = size_t(dims());
    for (size_t i = 0; i < rows.size(); ++i)
        rows[i] = rows[i] * std[i % d] + mean[i % d];
}

namespace {

Result<Eigen::VectorXf> statsVector(const NpzArchive& archive, const std::string& key,
                                    const std::string& path, bool motion) {
    auto it = archive.find(key);
    if (it == archive.end())
        return makeError(ErrorCode::NotFound, path + ": missing array '" + key + "'");
    const NpyArray& a = it->second;
    size_t width = a.shape.empty() ? 1 : a.shape.back();
    if (a.elementCount() != width)
        return makeError(ErrorCode::Shape,
                         path + ": '" + key +
                             "': expected shape (D,), (1, D) or (1, 1, D), found " +
                             a.shapeString());
    if (!a.isNumeric())
        return makeError(ErrorCode::Unsupported,
                         path + ": '" + key + "': expected a numeric array, found strings");
    LS_ASSIGN_OR_RETURN(std::vector<float> v, a.toFloats());
    if (motion && width == size_t(kDecaDims))
        width = kMotionDims;
    if (motion && width != size_t(kMotionDims))
        return makeError(
            ErrorCode::Shape,
            path + ": '" + key + "': expected 56 or 184 values, found " + std::to_string(width));
    Eigen::VectorXf out(width);
    for (size_t i = 0; i < width; ++i) {
        if (!std::isfinite(v[i]))
            return makeError(ErrorCode::Value, path + ": '" + key + "': element " +
                                                   std::to_string(i) + " is not finite");
        out[Eigen::Index(i)] = v[i];
    }
    return out;
}

Result<NormStats> statsPair(const NpzArchive& archive, const std::string& suffix,
                            const std::string& path, bool motion) {
    LS_ASSIGN_OR_RETURN(Eigen::VectorXf mean,
                        statsVector(archive, "body_mean_" + suffix, path, motion));
    LS_ASSIGN_OR_RETURN(Eigen::VectorXf stddev,
                        statsVector(archive, "body_std_" + suffix, path, motion));
    if (mean.size() != stddev.size())
        return makeError(ErrorCode::Mismatch, path + ": body_mean_" + suffix + " and body_std_" +
                                                  suffix + " differ in length");
    return NormStats{mean, stddev};
}

}  // namespace

Result<ReferenceStats> readReferenceStats(const std::string& path) {
    LS_ASSIGN_OR_RETURN(NpzArchive archive, readNpz(path));
    ReferenceStats stats;
    LS_ASSIGN_OR_RETURN(stats.speaker, statsPair(archive, "X", path, true));
    LS_ASSIGN_OR_RETURN(stats.listener, statsPair(archive, "Y", path, true));
    LS_ASSIGN_OR_RETURN(stats.audio, statsPair(archive, "audio", path, false));
    return stats;
}

}  // namespace ls
