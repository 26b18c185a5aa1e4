#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/base/result.h"

namespace ls {

// Per-dimension normalisation: x_norm = (x - mean) / std. Unlike the reference (whose "std" is
// the std over sequences of each sequence's temporal std), this is the true per-dimension
// mean and std over all frames of all sequences.
struct NormStats {
    Eigen::VectorXf mean;
    Eigen::VectorXf std;

    int dims() const { return static_cast<int>(mean.size()); }
    // Accumulates over row-major rows of `dims` values; std is floored at `minStd`.
    static NormStats compute(const std::vector<float>& rows, int dims, float minStd = 1e-6f);
    // Identity stats (mean 0, std 1).
    static NormStats identity(int dims);

    // In-place on row-major rows of dims() values.
    void normalize(std::vector<float>& rows) const;
    void denormalize(std::vector<float>& rows) const;
    template <typename Derived>
    void normalize(Eigen::MatrixBase<Derived>& rows) const {
        for (Eigen::Index r = 0; r < rows.rows(); ++r)
            rows.row(r) = (rows.row(r) - mean.transpose()).cwiseQuotient(std.transpose());
    }
    template <typename Derived>
    void denormalize(Eigen::MatrixBase<Derived>& rows) const {
        for (Eigen::Index r = 0; r < rows.rows(); ++r)
            rows.row(r) = rows.row(r).cwiseProduct(std.transpose()) + mean.transpose();
    }
};

// The three stats sets of the reference's "*_preprocess_core.npz".
struct ReferenceStats {
    NormStats speaker;   // body_mean_X / body_std_X
    NormStats listener;  // body_mean_Y / body_std_Y
    NormStats audio;     // body_mean_audio / body_std_audio
};

// Reads a reference stats npz. Arrays may be (D,), (1,D) or (1,1,D); widths of 184 are cut to
// the 56 used columns. Errors name the file and the missing or misshapen member.
Result<ReferenceStats> readReferenceStats(const std::string& path);

}  // namespace ls
