#pragma once

#include <vector>

#include <Eigen/Core>

namespace ls {

// A 2D map of the code vectors (docs/inspector.md, "Map"): PCA over the K code vectors
// (centred, Eigen's SelfAdjointEigenSolver on the d x d covariance), each code projected on the
// two leading axes. Deterministic: each axis's sign is fixed so that its largest-magnitude
// entry is positive.
struct CodeMap {
    Eigen::MatrixX2f coordinates;  // K x 2
    double explained[2] = {0, 0};  // variance share of each axis in [0, 1]
    std::vector<std::vector<int>>
        neighbours;  // K rows: nearest codes (Euclidean in d), closest first
    std::vector<std::vector<float>> neighbourDistance;  // the matching distances
};

// `vectors` K x d (codebookVectors). `neighbourCount` per code (clamped to K - 1).
CodeMap computeCodeMap(const Eigen::MatrixXf& vectors, int neighbourCount = 5);

}  // namespace ls
