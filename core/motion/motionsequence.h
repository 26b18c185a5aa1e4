#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/base/result.h"
#include "core/types/sizes.h"

namespace ls {

// Column layout of one motion frame: core/types/sizes.h.
inline constexpr int kDecaDims = 184;  // width of the released arrays (56 + 128 detail)

using MotionMatrix = Eigen::Matrix<float, Eigen::Dynamic, kMotionDims, Eigen::RowMajor>;

// Head orientation as Euler angles in radians. pitch > 0: head tilts down (chin towards chest),
// the nod axis; yaw > 0: turns to the subject's left; roll > 0: tilts towards the left shoulder.
struct EulerAngles {
    double pitch = 0, yaw = 0, roll = 0;
};

// Converts axis-angle (x, y, z) with angle = |v| to Euler angles (X pitch, Y yaw, Z roll; R =
// Rz * Ry * Rx). The inverse of eulerToAxisAngle.
EulerAngles axisAngleToEuler(const Eigen::Vector3f& axisAngle);
Eigen::Vector3f eulerToAxisAngle(const EulerAngles& angles);

// frames x 56 FLAME motion at `fps`: [expression 0:50 | global rotation 50:53 | jaw 53:56].
class MotionSequence final {
public:
    MotionSequence() = default;
    explicit MotionSequence(int frames, double fps = kDefaultFps);
    MotionSequence(MotionMatrix data, double fps);
    // From row-major frames x 56 values; Shape error if the size is not a multiple of 56.
    static Result<MotionSequence> fromValues(const std::vector<float>& values, double fps,
                                             const std::string& name);

    int frames() const { return static_cast<int>(m_data.rows()); }
    double fps() const { return m_fps; }
    double durationSeconds() const { return frames() / m_fps; }
    bool empty() const { return m_data.rows() == 0; }

    MotionMatrix& data() { return m_data; }
    const MotionMatrix& data() const { return m_data; }

    // 50 expression coefficients of frame t.
    Eigen::Matrix<float, 1, kExpressionDims> expression(int t) const;
    Eigen::Vector3f globalRotation(int t) const;
    Eigen::Vector3f jaw(int t) const;
    EulerAngles headEuler(int t) const;
    // Pitch per frame (radians): the nod signal.
    std::vector<double> pitchSeries() const;

    // Frames [start, start + count), clamped to the sequence.
    MotionSequence slice(int start, int count) const;
    // Exactly `frames` frames: cut, or extended by holding the last frame (zeros when empty).
    MotionSequence heldTo(int frames) const;
    // Fails with Value naming `name`, the frame and the column of the first non-finite value.
    Status checkFinite(const std::string& name) const;
    // The same motion at another frame rate: each output frame linearly interpolated between
    // the two nearest input frames (the parameters are small rotations and blendshape weights),
    // round(duration * fps) frames. Returns *this unchanged when the rates agree.
    MotionSequence resampled(double fps) const;

private:
    MotionMatrix m_data;
    double m_fps = kDefaultFps;
};

}  // namespace ls
