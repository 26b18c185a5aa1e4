#include "core/motion/motionsequence.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace ls {

EulerAngles axisAngleToEuler(const Eigen::Vector3f& axisAngle) {
    const double angle = axisAngle.cast<double>().norm();
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    if (angle > 1e-12)
        r = Eigen::AngleAxisd(angle, axisAngle.cast<double>() / angle).toRotationMatrix();
    // R = Rz(roll) * Ry(yaw) * Rx(pitch)
    EulerAngles e;
    const double sy = std::clamp(-r(2, 0), -1.0, 1.0);
    e.yaw = std::asin(sy);
    if (std::fabs(sy) < 0.999999) {
        e.pitch = std::atan2(r(2, 1), r(2, 2));
        e.roll = std::atan2(r(1, 0), r(0, 0));
    } else {  // gimbal lock: put everything into pitch
        e.pitch = std::atan2(-r(1, 2), r(1, 1));
        e.roll = 0.0;
    }
    return e;
}

Eigen::Vector3f eulerToAxisAngle(const EulerAngles& angles) {
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(angles.roll, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(angles.yaw, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(angles.pitch, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const Eigen::AngleAxisd aa(r);
    return (aa.axis() * aa.angle()).cast<float>();
}

MotionSequence::MotionSequence(int frames, double fps)
    : m_data(MotionMatrix::Zero(std::max(frames, 0), kMotionDims)), m_fps(fps) {}

MotionSequence::MotionSequence(MotionMatrix data, double fps)
    : m_data(std::move(data)), m_fps(fps) {}

Result<MotionSequence> MotionSequence::fromValues(const std::vector<float>& values, double fps,
                                                  const std::string& name) {
    if (values.size() % kMotionDims != 0)
        return makeError(ErrorCode::Shape, name + ": expected frames x 56 values, found " +
                                               std::to_string(values.size()) +
                                               " (not a multiple of 56)");
    const int frames = int(values.size() / kMotionDims);
    MotionSequence seq(frames, fps);
    std::copy(values.begin(), values.end(), seq.m_data.data());
    return seq;
}

Eigen::Matrix<float, 1, kExpressionDims> MotionSequence::expression(int t) const {
    return m_data.block<1, kExpressionDims>(t, 0);
}

Eigen::Vector3f MotionSequence::globalRotation(int t) const {
    return m_data.block<1, 3>(t, kRotationOffset).transpose();
}

Eigen::Vector3f MotionSequence::jaw(int t) const {
    return m_data.block<1, 3>(t, kJawOffset).transpose();
}

EulerAngles MotionSequence::headEuler(int t) const {
    return axisAngleToEuler(globalRotation(t));
}

std::vector<double> MotionSequence::pitchSeries() const {
    std::vector<double> pitch(static_cast<size_t>(frames()));
    for (int t = 0; t < frames(); ++t)
        pitch[size_t(t)] = headEuler(t).pitch;
    return pitch;
}

MotionSequence MotionSequence::slice(int start, int count) const {
    start = std::clamp(start, 0, frames());
    count = std::clamp(count, 0, frames() - start);
    return MotionSequence(m_data.middleRows(start, count), m_fps);
}

MotionSequence MotionSequence::heldTo(int frames) const {
    frames = std::max(frames, 0);
    if (frames == this->frames())
        return *this;
    MotionSequence out(frames, m_fps);
    const int kept = std::min(frames, this->frames());
    out.m_data.topRows(kept) = m_data.topRows(kept);
    if (kept > 0)
        out.m_data.bottomRows(frames - kept).rowwise() = m_data.row(kept - 1);
    return out;
}

Status MotionSequence::checkFinite(const std::string& name) const {
    for (int t = 0; t < frames(); ++t)
        for (int c = 0; c < kMotionDims; ++c)
            if (!std::isfinite(m_data(t, c)))
                return makeError(ErrorCode::Value, name + ": frame " + std::to_string(t) +
                                                       ", column " + std::to_string(c) +
                                                       ": value is not finite");
    return {};
}

MotionSequence MotionSequence::resampled(double fps) const {
    if (fps <= 0 || std::abs(fps - m_fps) < 1e-9 || empty())
        return *this;
    const int n = std::max(1, int(std::lround(durationSeconds() * fps)));
    MotionSequence out(n, fps);
    for (int t = 0; t < n; ++t) {
        const double p = std::clamp(t / fps * m_fps, 0.0, double(frames() - 1));
        const int a = int(std::floor(p));
        const int b = std::min(a + 1, frames() - 1);
        const float w = float(p - a);
        out.m_data.row(t) = (1.0f - w) * m_data.row(a) + w * m_data.row(b);
    }
    return out;
}

}  // namespace ls
