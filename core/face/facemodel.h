#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/base/result.h"
#include "core/motion/motionsequence.h"

namespace ls {

// Vertex positions, vertices x 3, in metres. Coordinates follow FLAME: +y up, +z out of the
// face (towards a camera looking at it), +x towards the subject's left. With this frame a
// positive rotation about +x tilts the head down (pitch > 0 = nod down) and a positive rotation
// about +y turns it to the subject's left, matching EulerAngles in core/motion.
using Vertices = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;
// Triangles, triangles x 3 vertex ids, counter-clockwise seen from outside (outward normals).
using Triangles = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
// Per-vertex RGB colour in [0, 1], vertices x 3.
using VertexColors = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

// A point on the mesh surface: barycentric weights over one triangle, so it follows the
// posed mesh.
struct SurfacePoint {
    int triangle = 0;
    std::array<float, 3> weights{1.0f, 0.0f, 0.0f};
};

// The 68-point landmark scheme of the common face-landmark convention (iBUG 300-W, the
// order dlib's shape predictor uses): 0-16 jaw line (0 = subject's right ear side), 17-21 right
// brow, 22-26 left brow, 27-30 nose bridge to tip, 31-35 nostrils, 36-41 right eye, 42-47 left
// eye, 48-59 outer lip (48 right corner, 51 upper mid, 54 left corner, 57 lower mid), 60-67
// inner lip (62 upper inner mid, 66 lower inner mid).
inline constexpr int kLandmarkCount = 68;
namespace landmark {
inline constexpr int kChin = 8;
inline constexpr int kRightBrowOuter = 17;
inline constexpr int kRightBrowInner = 21;
inline constexpr int kLeftBrowInner = 22;
inline constexpr int kLeftBrowOuter = 26;
inline constexpr int kNoseBridge = 27;
inline constexpr int kNoseTip = 30;
inline constexpr int kRightEyeOuter = 36;
inline constexpr int kRightEyeInner = 39;
inline constexpr int kLeftEyeInner = 42;
inline constexpr int kLeftEyeOuter = 45;
inline constexpr int kMouthRightCorner = 48;
inline constexpr int kUpperLipMid = 51;
inline constexpr int kMouthLeftCorner = 54;
inline constexpr int kLowerLipMid = 57;
inline constexpr int kUpperLipInnerMid = 62;
inline constexpr int kLowerLipInnerMid = 66;
}  // namespace landmark

// What turns a joint of a face's skeleton: nothing (it stays at rest), the global head rotation
// (columns 50:53) or the jaw rotation (53:56), as its local rotation about its origin.
enum class JointDrive { None, Head, Jaw };

// A joint of a face's skeleton: its parent (-1 for a root; parents come first), its origin at
// rest (metres, in the face's frame) and what turns it.
struct FaceJoint {
    std::string name;
    int parent = -1;
    Eigen::Vector3f origin = Eigen::Vector3f::Zero();
    JointDrive drive = JointDrive::None;
};

// The face as standard linear blend skinning over a joint hierarchy, what glTF and other
// interchange formats animate: a vertex is sum_i weights(v, i) * G_{joints(v, i)} * p, where G_j
// is joint j's world transform times the inverse of its rest transform, and p the vertex after
// the expression blendshapes. Four influences per vertex (unused ones weigh 0), each vertex's
// weights sum to 1. `exact` says whether it reproduces FaceModel::pose; where it does not,
// `approximation` says what it leaves out.
struct FaceSkeleton {
    std::vector<FaceJoint> joints;
    Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor> influenceJoints;
    Eigen::Matrix<float, Eigen::Dynamic, 4, Eigen::RowMajor> influenceWeights;
    bool exact = true;
    std::string approximation;
};

// A face: a fixed-topology mesh posed from one 56-column motion frame (expression 0:50,
// global head rotation 50:53 and jaw 53:56, axis-angle in radians) by linear blend skinning.
// Implementations: ProxyHead (built in) and FlameModel (a user-supplied FLAME .npz).
// Thread-safety: const member functions may be called concurrently.
class FaceModel {
public:
    virtual ~FaceModel() = default;

    // Short identifier for provenance and the UI ("proxy", "flame:<file name>").
    virtual std::string name() const = 0;
    virtual int vertexCount() const = 0;
    virtual const Triangles& triangles() const = 0;
    virtual const VertexColors& vertexColors() const = 0;
    // The rest pose (all 56 parameters zero).
    virtual const Vertices& neutral() const = 0;
    // Poses one frame: `frame` points to 56 floats. Writes vertexCount() x 3 into `out`.
    virtual void pose(const float* frame, Vertices& out) const = 0;
    // The 68 landmarks as surface points, or empty when the model has none (a FLAME file
    // without a landmark embedding); landmark-based measures then fail with NotFound.
    virtual const std::vector<SurfacePoint>& landmarks() const = 0;

    // Expression component k (0..49) as a displacement field at rest, vertices x 3 (metres per
    // unit coefficient). The default poses a frame with only that coefficient at 1; both faces
    // are linear in the expression at rest, so that is exact.
    virtual Vertices expressionShape(int k) const;
    // A readable name for expression component k ("expression07" unless the face knows better).
    virtual std::string expressionName(int k) const;
    // The skeleton that poses this face by plain linear blend skinning (exports).
    virtual FaceSkeleton skeleton() const = 0;

    // Convenience: pose frame t of `motion`.
    Vertices pose(const MotionSequence& motion, int t) const;

    // The landmarks of one posed frame (landmarks().size() x 3). The default poses the whole
    // mesh; models override it with a path that poses only the vertices the landmarks use
    // (synchrony curves pose every frame of a clip after each edit).
    virtual Vertices poseLandmarks(const float* frame) const;
};

// Evaluates surface points on posed vertices: points.size() x 3.
Vertices surfacePositions(const Vertices& vertices, const Triangles& triangles,
                          const std::vector<SurfacePoint>& points);

// Area-weighted per-vertex unit normals, vertices x 3 (+z for a vertex no triangle uses).
Vertices vertexNormals(const Vertices& vertices, const Triangles& triangles);

// Rodrigues: the rotation matrix of an axis-angle vector (3 floats, radians; angle = norm).
Eigen::Matrix3f axisAngleToMatrix(const float* axisAngle);

}  // namespace ls
