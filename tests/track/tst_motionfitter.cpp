// The motion fit on synthetic landmarks: the proxy head posed with a known motion and projected
// by a known camera, fitted back.

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "core/face/facemeasures.h"
#include "core/face/proxyhead.h"
#include "core/track/motionfitter.h"
#include "tests/facetestutil.h"

namespace ls {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The proxy head under another name (test::Renamed): the fitter then chooses components by
// observability.
using test::Renamed;

class NoLandmarks final : public test::ForwardingFace {
public:
    using ForwardingFace::ForwardingFace;
    std::string name() const override { return "bare"; }
    const std::vector<SurfacePoint>& landmarks() const override { return m_empty; }

private:
    std::vector<SurfacePoint> m_empty;
};

// Landmarks of the face posed with `motion` (rotation included, as the model poses it) seen
// from a camera `distance` metres in front of it.
Landmarks2D observe(const FaceModel& face, const std::vector<float>& motion,
                    const PinholeCamera& cam, double distance, const Eigen::Vector2d& shift) {
    Vertices v;
    face.pose(motion.data(), v);
    const Vertices lm = surfacePositions(v, face.triangles(), face.landmarks());
    Landmarks2D out;
    for (int i = 0; i < 68; ++i) {
        const Eigen::Vector3d p(lm(i, 0) + shift.x(), -lm(i, 1) + shift.y(), distance - lm(i, 2));
        out(i, 0) = cam.focal * p.x() / p.z() + cam.cx;
        out(i, 1) = cam.focal * p.y() / p.z() + cam.cy;
    }
    return out;
}

TEST(MotionFitter, RecoversPoseJawAndNamedExpressionsFromExactLandmarks) {
    ProxyHead head;
    auto fitter = MotionFitter::create(head, MotionFitSettings{});
    ASSERT_TRUE(fitter.ok()) << fitter.error().message;
    EXPECT_EQ(fitter->fittedExpressions(), (std::vector<int>{0, 1, 2, 3, 4}));
    const PinholeCamera cam = PinholeCamera::forVideo(640, 360);

    struct Case {
        EulerAngles head;
        double jaw;
        std::array<float, 5> expr;
    };
    const Case cases[] = {
        {{0.0, 0.0, 0.0}, 0.0, {0, 0, 0, 0, 0}},
        {{0.2, -0.25, 0.1}, 0.15, {0.5, 1.0, 0.0, 0.0, 0.0}},
        {{-0.15, 0.3, -0.2}, 0.05, {0.0, -0.2, 1.0, 1.2, 0.0}},
        {{0.05, 0.1, 0.3}, 0.25, {1.0, 0.0, 0.5, 0.0, 0.5}},
    };
    for (const Case& c : cases) {
        std::vector<float> motion(kMotionDims, 0.0f);
        for (int k = 0; k < 5; ++k)
            motion[size_t(k)] = c.expr[size_t(k)];
        const Eigen::Vector3f aa = eulerToAxisAngle(c.head);
        for (int i = 0; i < 3; ++i)
            motion[size_t(kRotationOffset + i)] = aa(i);
        motion[kJawOffset] = float(c.jaw);
        const Landmarks2D x = observe(head, motion, cam, 0.6, {0.02, -0.01});
        const FitResult fit = fitter->fit(x, cam, nullptr);
        // The fit is robust (Huber): judge it by the typical point, not the worst one.
        const Landmarks2D proj = fitter->project(fit.state, cam);
        std::vector<double> err(68);
        for (int i = 0; i < 68; ++i)
            err[size_t(i)] = (proj.row(i) - x.row(i)).norm();
        std::sort(err.begin(), err.end());
        EXPECT_LT(err[60], 1.0) << "90th percentile point error, pixels";
        std::vector<float> got(kMotionDims);
        fitter->toMotion(fit.state, got.data());
        const EulerAngles e = axisAngleToEuler(Eigen::Vector3f(
            got[kRotationOffset], got[kRotationOffset + 1], got[kRotationOffset + 2]));
        EXPECT_NEAR(e.pitch, c.head.pitch, 1.0 * kDeg);
        EXPECT_NEAR(e.yaw, c.head.yaw, 1.0 * kDeg);
        EXPECT_NEAR(e.roll, c.head.roll, 1.0 * kDeg);
        EXPECT_NEAR(got[kJawOffset], c.jaw, 0.03);
        for (int k = 0; k < 5; ++k)
            EXPECT_NEAR(got[size_t(k)], c.expr[size_t(k)], 0.2) << "expression " << k;
    }
}

TEST(MotionFitter, ChoosesObservableComponentsForOtherModels) {
    ProxyHead head;
    Renamed other(head);
    MotionFitSettings s;
    s.maxExpressions = 6;
    auto fitter = MotionFitter::create(other, s);
    ASSERT_TRUE(fitter.ok());
    ASSERT_LE(fitter->fittedExpressions().size(), 6u);
    ASSERT_FALSE(fitter->fittedExpressions().empty());
    for (int k : fitter->fittedExpressions())
        EXPECT_GE(fitter->expressionEffect()[size_t(k)], s.minEffect);
    EXPECT_GT(fitter->jawEffect(), 0.0);
}

TEST(MotionFitter, RefusesModelsWithoutLandmarksAndBadIndices) {
    ProxyHead head;
    NoLandmarks bare(head);
    auto a = MotionFitter::create(bare, MotionFitSettings{});
    ASSERT_FALSE(a.ok());
    EXPECT_EQ(a.error().code, ErrorCode::NotFound);
    MotionFitSettings s;
    s.expressions = {3, 50};
    auto b = MotionFitter::create(head, s);
    ASSERT_FALSE(b.ok());
    EXPECT_EQ(b.error().code, ErrorCode::InvalidArgument);
}

}  // namespace
}  // namespace ls
