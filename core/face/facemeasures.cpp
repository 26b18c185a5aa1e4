#include "core/face/facemeasures.h"

#include <cmath>

namespace ls {

namespace {

Status requireLandmarks(const FaceModel& face) {
    if (face.landmarks().size() != size_t(kLandmarkCount))
        return makeError(ErrorCode::NotFound,
                         face.name() + ": the face model has no 68-point landmark embedding");
    return {};
}

}  // namespace

Result<Eigen::MatrixXf> landmarkSeries(const FaceModel& face, const MotionSequence& motion) {
    LS_TRY(requireLandmarks(face));
    Eigen::MatrixXf out(motion.frames(), kLandmarkCount * 3);
    for (int t = 0; t < motion.frames(); ++t) {
        const Vertices lm = face.poseLandmarks(motion.data().row(t).data());
        for (int i = 0; i < kLandmarkCount; ++i)
            for (int k = 0; k < 3; ++k)
                out(t, i * 3 + k) = lm(i, k);
    }
    return out;
}

double lipCurvature(const Vertices& lm) {
    if (lm.rows() < kLandmarkCount)
        return 0.0;
    using namespace landmark;
    const double width = (lm.row(kMouthLeftCorner) - lm.row(kMouthRightCorner)).norm();
    if (!(width > 1e-9))
        return 0.0;
    const double cornerY = 0.5 * (lm(kMouthRightCorner, 1) + lm(kMouthLeftCorner, 1));
    const double midY = 0.25 * (lm(kUpperLipMid, 1) + lm(kLowerLipMid, 1) +
                                lm(kUpperLipInnerMid, 1) + lm(kLowerLipInnerMid, 1));
    return (cornerY - midY) / width;
}

Result<std::vector<double>> lipCurvatureSeries(const FaceModel& face,
                                               const MotionSequence& motion) {
    LS_TRY(requireLandmarks(face));
    std::vector<double> out(size_t(motion.frames()));
    Eigen::Matrix<float, 1, kMotionDims> frame, previous;
    for (int t = 0; t < motion.frames(); ++t) {
        frame = motion.data().row(t);
        // The head's own frame: only the global rotation is removed; the jaw and expression
        // stay, so a nod never changes the measure.
        frame.segment<3>(kRotationOffset).setZero();
        // Runs of equal frames (a held pose, the rest pose of windows not generated yet) are
        // posed once.
        out[size_t(t)] = t > 0 && frame == previous
                             ? out[size_t(t) - 1]
                             : lipCurvature(face.poseLandmarks(frame.data()));
        previous = frame;
    }
    return out;
}

std::vector<double> nodSeries(const MotionSequence& motion) {
    return motion.pitchSeries();
}

std::vector<double> nodVelocitySeries(const MotionSequence& motion) {
    const std::vector<double> pitch = nodSeries(motion);
    const size_t n = pitch.size();
    std::vector<double> v(n, 0.0);
    if (n < 2)
        return v;
    const double fps = motion.fps();
    v[0] = (pitch[1] - pitch[0]) * fps;
    v[n - 1] = (pitch[n - 1] - pitch[n - 2]) * fps;
    for (size_t t = 1; t + 1 < n; ++t)
        v[t] = (pitch[t + 1] - pitch[t - 1]) * 0.5 * fps;
    return v;
}

}  // namespace ls
