#include "core/interchange/arkitcsv.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Dense>

#include "core/base/fileio.h"
#include "core/face/proxyhead.h"

namespace ls {

namespace {

constexpr std::array<const char*, kArkitBlendshapes> kNames = {"EyeBlinkLeft",
                                                               "EyeLookDownLeft",
                                                               "EyeLookInLeft",
                                                               "EyeLookOutLeft",
                                                               "EyeLookUpLeft",
                                                               "EyeSquintLeft",
                                                               "EyeWideLeft",
                                                               "EyeBlinkRight",
                                                               "EyeLookDownRight",
                                                               "EyeLookInRight",
                                                               "EyeLookOutRight",
                                                               "EyeLookUpRight",
                                                               "EyeSquintRight",
                                                               "EyeWideRight",
                                                               "JawForward",
                                                               "JawRight",
                                                               "JawLeft",
                                                               "JawOpen",
                                                               "MouthClose",
                                                               "MouthFunnel",
                                                               "MouthPucker",
                                                               "MouthRight",
                                                               "MouthLeft",
                                                               "MouthSmileLeft",
                                                               "MouthSmileRight",
                                                               "MouthFrownLeft",
                                                               "MouthFrownRight",
                                                               "MouthDimpleLeft",
                                                               "MouthDimpleRight",
                                                               "MouthStretchLeft",
                                                               "MouthStretchRight",
                                                               "MouthRollLower",
                                                               "MouthRollUpper",
                                                               "MouthShrugLower",
                                                               "MouthShrugUpper",
                                                               "MouthPressLeft",
                                                               "MouthPressRight",
                                                               "MouthLowerDownLeft",
                                                               "MouthLowerDownRight",
                                                               "MouthUpperUpLeft",
                                                               "MouthUpperUpRight",
                                                               "BrowDownLeft",
                                                               "BrowDownRight",
                                                               "BrowInnerUp",
                                                               "BrowOuterUpLeft",
                                                               "BrowOuterUpRight",
                                                               "CheekPuff",
                                                               "CheekSquintLeft",
                                                               "CheekSquintRight",
                                                               "NoseSneerLeft",
                                                               "NoseSneerRight",
                                                               "TongueOut"};

constexpr const char* kAngles[] = {"HeadYaw",     "HeadPitch",     "HeadRoll",
                                   "LeftEyeYaw",  "LeftEyePitch",  "LeftEyeRoll",
                                   "RightEyeYaw", "RightEyePitch", "RightEyeRoll"};

// The full-scale value of each semantic component (ARKit 1) on the proxy head.
constexpr double kJawFull = 0.35;   // rad of jaw opening
constexpr double kSmileFull = 1.5;  // the synthesiser's laughing smile
constexpr double kBrowFull = 1.2;   // docs/face.md's brow raise
constexpr double kBlinkFull = 1.5;  // lids closed
constexpr double kFrownFull = 1.0;
constexpr double kPressFull = 1.0;
constexpr double kMouthFull = 1.0;

int column(const char* name) {
    for (int i = 0; i < kArkitBlendshapes; ++i)
        if (std::string(kNames[size_t(i)]) == name)
            return i;
    return -1;
}

float unit(double v) {
    return float(std::clamp(v, 0.0, 1.0));
}

// The 68 landmarks' offsets from rest (204 values) for each expression component of `face`.
Eigen::MatrixXd landmarkOffsets(const FaceModel& face, int components) {
    std::array<float, kMotionDims> frame{};
    const Vertices rest = face.poseLandmarks(frame.data());
    Eigen::MatrixXd offsets(rest.size(), components);
    for (int k = 0; k < components; ++k) {
        frame.fill(0.0f);
        frame[size_t(k)] = 1.0f;
        const Vertices moved = face.poseLandmarks(frame.data());
        for (Eigen::Index r = 0; r < rest.rows(); ++r)
            for (int c = 0; c < 3; ++c)
                offsets(r * 3 + c, k) = double(moved(r, c)) - double(rest(r, c));
    }
    return offsets;
}

}  // namespace

const std::array<const char*, kArkitBlendshapes>& arkitBlendshapeNames() {
    return kNames;
}

std::string liveLinkFaceHeader() {
    std::string h = "Timecode,BlendShapeCount";
    for (const char* n : kNames)
        h += std::string(",") + n;
    for (const char* n : kAngles)
        h += std::string(",") + n;
    return h;
}

std::string liveLinkTimecode(int frame, double fps) {
    const double t = double(std::max(frame, 0)) / fps;
    const long whole = long(std::floor(t + 1e-9));
    const double sub = std::max(0.0, (t - double(whole)) * fps);
    long ff = long(std::floor(sub + 1e-6));
    long milli = std::lround((sub - double(ff)) * 1000.0);
    if (milli >= 1000) {
        ++ff;
        milli = 0;
    }
    if (milli < 0)
        milli = 0;
    char buf[48];
    std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld:%02ld.%03ld", whole / 3600, whole / 60 % 60,
                  whole % 60, ff, milli);
    return buf;
}

Result<ArkitMapping> arkitMappingFor(const FaceModel& face) {
    ArkitMapping mapping;
    mapping.face = face.name();
    if (dynamic_cast<const ProxyHead*>(&face)) {
        for (int s = 0; s < 5; ++s)
            mapping.semantic(s, s) = 1.0;
        return mapping;
    }
    if (face.landmarks().size() != size_t(kLandmarkCount))
        return makeError(ErrorCode::NotFound,
                         face.name() +
                             ": no 68-point landmark embedding, which the ARKit mapping is "
                             "fitted on (lmk_faces_idx / lmk_bary_coords in the FLAME .npz)");
    const ProxyHead proxy;
    const Eigen::MatrixXd P = landmarkOffsets(proxy, 5);
    const Eigen::MatrixXd L = landmarkOffsets(face, kExpressionDims);
    const Eigen::MatrixXd M = P.colPivHouseholderQr().solve(L);
    mapping.semantic = M;
    mapping.fitted = true;
    const double total = L.squaredNorm();
    mapping.landmarkR2 = total > 0 ? 1.0 - (L - P * M).squaredNorm() / total : 0.0;
    return mapping;
}

std::array<float, kLiveLinkValues> liveLinkValues(const float* frame, const ArkitMapping& mapping) {
    Eigen::Matrix<double, kExpressionDims, 1> e;
    for (int k = 0; k < kExpressionDims; ++k)
        e(k) = frame[k];
    const Eigen::Matrix<double, 5, 1> s = mapping.semantic * e;
    const double mouth = s(0), smile = s(1), brow = s(2), blink = s(3), press = s(4);
    std::array<float, kLiveLinkValues> v{};
    auto set = [&](const char* name, double value) { v[size_t(column(name))] = unit(value); };
    set("JawOpen", double(frame[kJawOffset]) / kJawFull);
    set("MouthSmileLeft", smile / kSmileFull);
    set("MouthSmileRight", smile / kSmileFull);
    set("MouthFrownLeft", -smile / kFrownFull);
    set("MouthFrownRight", -smile / kFrownFull);
    set("BrowInnerUp", brow / kBrowFull);
    set("BrowOuterUpLeft", brow / kBrowFull);
    set("BrowOuterUpRight", brow / kBrowFull);
    set("BrowDownLeft", -brow / kBrowFull);
    set("BrowDownRight", -brow / kBrowFull);
    set("EyeBlinkLeft", blink / kBlinkFull);
    set("EyeBlinkRight", blink / kBlinkFull);
    set("MouthPressLeft", press / kPressFull);
    set("MouthPressRight", press / kPressFull);
    set("MouthLowerDownLeft", mouth / kMouthFull);
    set("MouthLowerDownRight", mouth / kMouthFull);
    set("MouthClose", -mouth / kMouthFull);
    const EulerAngles head = axisAngleToEuler(Eigen::Vector3f(
        frame[kRotationOffset], frame[kRotationOffset + 1], frame[kRotationOffset + 2]));
    v[kArkitBlendshapes + 0] = float(head.yaw);
    v[kArkitBlendshapes + 1] = float(head.pitch);
    v[kArkitBlendshapes + 2] = float(head.roll);
    return v;
}

Result<std::string> toLiveLinkCsv(const MotionSequence& motion, const ArkitMapping& mapping,
                                  const std::string& name) {
    if (motion.empty())
        return makeError(ErrorCode::Value, name + ": the performance has no frames");
    LS_TRY(motion.checkFinite(name));
    std::string out = liveLinkFaceHeader() + "\n";
    out.reserve(out.size() + size_t(motion.frames()) * 400);
    char buf[32];
    for (int t = 0; t < motion.frames(); ++t) {
        out += liveLinkTimecode(t, motion.fps());
        out += ",61";
        const std::array<float, kLiveLinkValues> v =
            liveLinkValues(motion.data().row(t).data(), mapping);
        for (float x : v) {
            std::snprintf(buf, sizeof buf, ",%.6f", double(x));
            out += buf;
        }
        out += "\n";
    }
    return out;
}

Status writeLiveLinkCsv(const std::string& path, const MotionSequence& motion,
                        const FaceModel& face) {
    LS_ASSIGN_OR_RETURN(const ArkitMapping mapping, arkitMappingFor(face));
    LS_ASSIGN_OR_RETURN(const std::string text, toLiveLinkCsv(motion, mapping, path));
    return writeFileAtomic(path, text);
}

}  // namespace ls
