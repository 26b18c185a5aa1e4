#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/base/result.h"
#include "core/face/facemodel.h"
#include "core/track/landmarkdetector.h"

namespace ls {

// A pinhole camera: pixels, principal point (cx, cy), no distortion. Camera frame: x right,
// y down, z forward (into the scene).
struct PinholeCamera {
    double focal = 600.0;  // pixels
    double cx = 320.0, cy = 180.0;
    // A camera for a width x height video with a 50 degree horizontal field of view on the
    // longer side (a typical webcam or phone), principal point at the centre.
    static PinholeCamera forVideo(int width, int height, double focalPx = 0.0);
};

struct MotionFitSettings {
    // Expression components to fit. Empty: automatic (see docs/tracking.md): for the proxy head
    // the five named synthetic components 0-4 (mouth open, smile, brow raise, blink, lip press);
    // for other models the `maxExpressions` components that move the 68 landmarks most, among
    // those that move them at all (>= minEffect).
    std::vector<int> expressions;
    int maxExpressions = 10;
    // Landmark displacement per unit coefficient, RMS over the 68 points, as a fraction of the
    // model's inter-ocular distance, below which a component counts as unobservable.
    double minEffect = 0.005;
    // The regularised least squares is a MAP estimate: landmark noise (per coordinate, as a
    // fraction of the inter-ocular distance) and Gaussian priors on the coefficients.
    double landmarkNoise = 0.03;
    double expressionPriorStd = 1.0;  // coefficient units
    double jawPriorStd = 0.3;         // radians
    // Relative weight of the jaw-line contour points 0-5 and 11-16 (they slide along the
    // silhouette as the head turns, which fixed surface points cannot follow).
    double contourWeight = 0.3;
    // Huber scale of the reprojection error, as a fraction of the inter-ocular distance: points
    // further off than this (occluded or mislocated) pull with constant force.
    double robustScale = 0.08;
    int maxIterations = 12;
};

// The pose and the observable coefficients of one frame.
struct FitState {
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // head rotation, model frame
    Eigen::Vector3d translation = Eigen::Vector3d(0, 0, 1);  // camera frame, metres
    double jaw = 0.0;                                        // jaw opening about x, radians
    Eigen::VectorXd expression;  // one value per fittedExpressions() entry
    bool valid = false;
};

struct FitResult {
    FitState state;
    // RMS reprojection error of the best 61 of the 68 points (the worst 10% trimmed), pixels.
    double rmsPixels = 0.0;
    double rmsRelative = 0.0;  // the same as a fraction of the observed inter-ocular distance
    int iterations = 0;
};

// Fits the 56-column motion layout to 2D landmarks with a face model's own 3D landmarks:
// head rotation and translation by a perspective-n-point fit, jointly with the jaw opening and
// the observable expression coefficients, by Levenberg-Marquardt on the weighted reprojection
// error plus Gaussian priors on the coefficients (regularised least squares). The landmark
// response to expressions is linear (blendshapes), the response to the jaw is tabulated from
// the model's own skinning. Eigen only. Immutable after create(); fit() may run concurrently.
class MotionFitter final {
public:
    // NotFound when the model has no landmarks (a FLAME file without a landmark embedding);
    // InvalidArgument for an expression index outside 0..49.
    static Result<MotionFitter> create(const FaceModel& face, const MotionFitSettings& settings);

    const FaceModel& face() const { return *m_face; }
    const std::vector<int>& fittedExpressions() const { return m_expressions; }
    // Landmark effect of every expression component (RMS displacement per unit coefficient as
    // a fraction of the inter-ocular distance), 50 values: what is observable.
    const std::vector<double>& expressionEffect() const { return m_effect; }
    double jawEffect() const { return m_jawEffect; }  // the same per radian of jaw opening
    double interOcularMetres() const { return m_iod; }

    // Fits one frame. `start` (may be null or invalid) warm-starts from the previous frame;
    // otherwise the pose is initialised from the eye line and the face size.
    FitResult fit(const Landmarks2D& points, const PinholeCamera& camera,
                  const FitState* start) const;
    // The 56 motion values of a state (expression components not fitted are 0, jaw (jaw, 0, 0)).
    void toMotion(const FitState& state, float* frame56) const;
    // The model's 68 landmarks for a state, in the head frame (rotation not applied), metres.
    Eigen::Matrix<double, 68, 3> headLandmarks(const FitState& state) const;
    // Camera-frame position of model-frame points (rows) under the state's rigid pose.
    Eigen::MatrixX3d toCamera(const FitState& state, const Eigen::MatrixX3d& modelPoints) const;
    // Projected positions of the fitted landmarks, pixels.
    Landmarks2D project(const FitState& state, const PinholeCamera& camera) const;

private:
    MotionFitter() = default;
    void jawLandmarks(double theta, Eigen::Matrix<double, 68, 3>& out,
                      Eigen::Matrix<double, 68, 3>* derivative) const;

    const FaceModel* m_face = nullptr;
    MotionFitSettings m_settings;
    std::vector<int> m_expressions;
    std::vector<double> m_effect;
    double m_jawEffect = 0.0;
    double m_iod = 0.06;
    // Landmarks (68 x 3, head frame) posed with jaw angle m_jawMin + k * m_jawStep.
    std::vector<Eigen::Matrix<double, 68, 3>> m_jawTable;
    double m_jawMin = -0.2, m_jawStep = 0.02;
    // Per fitted component: landmark displacement per unit coefficient (68 x 3).
    std::vector<Eigen::Matrix<double, 68, 3>> m_basis;
    std::array<double, 68> m_weights{};
};

// Rotation matrix <-> axis-angle vector (radians).
Eigen::Matrix3d rotationFromAxisAngle(const Eigen::Vector3d& v);
Eigen::Vector3d axisAngleFromRotation(const Eigen::Matrix3d& r);

}  // namespace ls
