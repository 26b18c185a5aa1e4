// glTF export: the file re-reads with tinygltf, holds what the performance needs, and a frame
// posed from the file alone (morph targets, then the skin with the animated joints) matches
// FaceModel::pose; the Khronos validator finds no errors (where scripts/install-deps installed
// it).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include <tiny_gltf.h>
#include <Eigen/Geometry>

#include "core/base/rng.h"
#include "core/face/flamemodel.h"
#include "core/face/proxyhead.h"
#include "core/interchange/gltfexport.h"
#include "tests/flametestutil.h"
#include "tests/testutil.h"

namespace ls {
namespace {

namespace tg = tinygltf;

// An accessor's floats (tightly packed or strided).
std::vector<float> floats(const tg::Model& m, int index) {
    const tg::Accessor& a = m.accessors[size_t(index)];
    const tg::BufferView& v = m.bufferViews[size_t(a.bufferView)];
    const int components = tg::GetNumComponentsInType(uint32_t(a.type));
    const size_t stride = v.byteStride ? v.byteStride : size_t(components) * sizeof(float);
    std::vector<float> out(a.count * size_t(components));
    const unsigned char* base =
        m.buffers[size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset;
    for (size_t i = 0; i < a.count; ++i)
        std::memcpy(&out[i * size_t(components)], base + i * stride,
                    size_t(components) * sizeof(float));
    return out;
}

std::vector<int> unsignedShorts(const tg::Model& m, int index) {
    const tg::Accessor& a = m.accessors[size_t(index)];
    const tg::BufferView& v = m.bufferViews[size_t(a.bufferView)];
    const int components = tg::GetNumComponentsInType(uint32_t(a.type));
    EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
    std::vector<int> out(a.count * size_t(components));
    const unsigned char* base =
        m.buffers[size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset;
    for (size_t i = 0; i < out.size(); ++i) {
        uint16_t x;
        std::memcpy(&x, base + i * 2, 2);
        out[i] = x;
    }
    return out;
}

// Frame `frame` of the file's one animation, posed from the file alone as a glTF viewer would.
Vertices poseFromGltf(const tg::Model& m, int frame) {
    const tg::Primitive& p = m.meshes[0].primitives[0];
    const std::vector<float> base = floats(m, p.attributes.at("POSITION"));
    std::vector<double> pos(base.begin(), base.end());
    const tg::Animation& anim = m.animations[0];
    std::map<int, Eigen::Quaterniond> rotation;
    for (const tg::AnimationChannel& c : anim.channels) {
        const std::vector<float> out = floats(m, anim.samplers[size_t(c.sampler)].output);
        if (c.target_path == "weights") {
            const size_t targets = p.targets.size();
            for (size_t k = 0; k < targets; ++k) {
                const std::vector<float> d = floats(m, p.targets[k].at("POSITION"));
                const double w = out[size_t(frame) * targets + k];
                for (size_t i = 0; i < pos.size(); ++i)
                    pos[i] += w * d[i];
            }
        } else if (c.target_path == "rotation") {
            const float* q = &out[size_t(frame) * 4];
            rotation[c.target_node] = Eigen::Quaterniond(q[3], q[0], q[1], q[2]);
        }
    }
    // World transforms of the nodes.
    std::vector<int> parent(m.nodes.size(), -1);
    for (size_t n = 0; n < m.nodes.size(); ++n)
        for (int c : m.nodes[n].children)
            parent[size_t(c)] = int(n);
    auto local = [&](int n) {
        const tg::Node& node = m.nodes[size_t(n)];
        Eigen::Affine3d t = Eigen::Affine3d::Identity();
        if (node.translation.size() == 3)
            t.translate(
                Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
        if (rotation.count(n))
            t.rotate(rotation.at(n));
        return t;
    };
    auto world = [&](int n) {
        Eigen::Affine3d t = Eigen::Affine3d::Identity();
        for (int k = n; k >= 0; k = parent[size_t(k)])
            t = local(k) * t;
        return t;
    };
    const tg::Skin& skin = m.skins[0];
    const std::vector<float> ibm = floats(m, skin.inverseBindMatrices);
    std::vector<Eigen::Affine3d> joint;
    for (size_t j = 0; j < skin.joints.size(); ++j) {
        Eigen::Matrix4d b;
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r)
                b(r, c) = ibm[j * 16 + size_t(c) * 4 + size_t(r)];
        joint.push_back(world(skin.joints[j]) * Eigen::Affine3d(b));
    }
    const std::vector<int> ids = unsignedShorts(m, p.attributes.at("JOINTS_0"));
    const std::vector<float> weights = floats(m, p.attributes.at("WEIGHTS_0"));
    const size_t n = base.size() / 3;
    Vertices out(Eigen::Index(n), 3);
    for (size_t v = 0; v < n; ++v) {
        const Eigen::Vector3d x(pos[v * 3], pos[v * 3 + 1], pos[v * 3 + 2]);
        Eigen::Vector3d y = Eigen::Vector3d::Zero();
        for (size_t i = 0; i < 4; ++i)
            y += weights[v * 4 + i] * (joint[size_t(ids[v * 4 + i])] * x);
        out.row(Eigen::Index(v)) = y.cast<float>().transpose();
    }
    return out;
}

// A lively performance: every expression component, the head and the jaw move.
MotionSequence performance(int frames, uint64_t seed) {
    MotionSequence m(frames);
    Rng rng(seed);
    for (int t = 0; t < frames; ++t) {
        const double phase = 2.0 * 3.14159265358979 * t / 24.0;
        for (int k = 0; k < kExpressionDims; ++k)
            m.data()(t, k) =
                float((k < 5 ? 0.8 : 0.3) * std::sin(phase + 0.37 * k) + 0.05 * rng.normal());
        m.data()(t, kRotationOffset) = float(0.25 * std::sin(phase));
        m.data()(t, kRotationOffset + 1) = float(0.2 * std::cos(0.5 * phase));
        m.data()(t, kRotationOffset + 2) = float(0.05 * std::sin(2 * phase));
        m.data()(t, kJawOffset) = float(0.15 + 0.12 * std::sin(1.3 * phase));
    }
    return m;
}

tg::Model load(const std::string& path) {
    tg::Model model;
    tg::TinyGLTF loader;
    std::string err, warn;
    const bool binary = path.size() > 4 && path.substr(path.size() - 4) == ".glb";
    const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                           : loader.LoadASCIIFromFile(&model, &err, &warn, path);
    EXPECT_TRUE(ok) << path << ": " << err;
    EXPECT_TRUE(err.empty()) << err;
    return model;
}

double maxError(const Vertices& a, const Vertices& b) {
    return double((a - b).rowwise().norm().maxCoeff());
}

const std::string kValidator = std::string(LS_SOURCE_DIR) + "/tests/tools/gltf-validator";

TEST(GltfExport, ProxyPerformanceReReadsAndPosesAsTheStudio) {
    const std::string dir = test::scratchDir("gltf-proxy");
    const ProxyHead face;
    const MotionSequence motion = performance(48, 3);
    GltfExportOptions options;
    options.provenanceJson = R"({"model":"test"})";
    auto summary = writeGltf(dir + "/take.glb", motion, face, options);
    ASSERT_TRUE(summary.ok()) << summary.error().message;
    EXPECT_EQ(summary->frames, 48);
    EXPECT_EQ(summary->morphTargets, 50);
    EXPECT_EQ(summary->joints, 4);
    EXPECT_TRUE(summary->exactSkin);
    EXPECT_EQ(summary->bytes, std::filesystem::file_size(dir + "/take.glb"));

    const tg::Model m = load(dir + "/take.glb");
    ASSERT_EQ(m.meshes.size(), 1u);
    ASSERT_EQ(m.animations.size(), 1u);
    EXPECT_EQ(m.animations[0].name, "performance");
    const tg::Primitive& p = m.meshes[0].primitives[0];
    EXPECT_EQ(p.targets.size(), 50u);
    EXPECT_EQ(m.accessors[size_t(p.attributes.at("POSITION"))].count, size_t(face.vertexCount()));
    const tg::Value& names = m.meshes[0].extras.Get("targetNames");
    ASSERT_TRUE(names.IsArray());
    ASSERT_EQ(names.ArrayLen(), 50u);
    EXPECT_EQ(names.Get(1).Get<std::string>(), "smile");
    EXPECT_EQ(names.Get(7).Get<std::string>(), "expression07");
    // One key per frame at the motion's rate.
    const std::vector<float> times = floats(m, m.animations[0].samplers[0].input);
    ASSERT_EQ(times.size(), 48u);
    EXPECT_FLOAT_EQ(times[47], 47.0f / 30.0f);
    EXPECT_EQ(m.asset.extras.Get("provenance").Get<std::string>(), R"({"model":"test"})");
    EXPECT_EQ(m.asset.extras.Get("frames").GetNumberAsInt(), 48);

    for (int t : {0, 11, 30, 47}) {
        const double e = maxError(poseFromGltf(m, t), face.pose(motion, t));
        EXPECT_LT(e, 2e-5) << "frame " << t << ": " << e << " m";
    }
}

TEST(GltfExport, GltfJsonVariantHoldsTheSameAnimation) {
    const std::string dir = test::scratchDir("gltf-json");
    const ProxyHead face;
    const MotionSequence motion = performance(12, 4);
    ASSERT_TRUE(writeGltf(dir + "/take.gltf", motion, face).ok());
    std::ifstream in(dir + "/take.gltf");
    std::string head(4, ' ');
    in.read(head.data(), 4);
    EXPECT_EQ(head[0], '{') << "a .gltf is JSON";
    const tg::Model m = load(dir + "/take.gltf");
    EXPECT_LT(maxError(poseFromGltf(m, 5), face.pose(motion, 5)), 2e-5);
}

TEST(GltfExport, OnlyTheComponentsThePerformanceUsesBecomeTargets) {
    const std::string dir = test::scratchDir("gltf-used");
    const ProxyHead face;
    MotionSequence motion(10);
    for (int t = 0; t < 10; ++t) {
        motion.data()(t, 1) = 0.1f * float(t);       // smile
        motion.data()(t, 3) = t == 4 ? 1.5f : 0.0f;  // a blink
        motion.data()(t, 20) = 1e-9f;                // below a micrometre: left out
    }
    auto summary = writeGltf(dir + "/take.glb", motion, face);
    ASSERT_TRUE(summary.ok());
    EXPECT_EQ(summary->morphTargets, 2);
    const tg::Model m = load(dir + "/take.glb");
    const tg::Value& names = m.meshes[0].extras.Get("targetNames");
    ASSERT_EQ(names.ArrayLen(), 2u);
    EXPECT_EQ(names.Get(0).Get<std::string>(), "smile");
    EXPECT_EQ(names.Get(1).Get<std::string>(), "blink");
    EXPECT_LT(maxError(poseFromGltf(m, 4), face.pose(motion, 4)), 2e-5);
}

TEST(GltfExport, UserFlameModelExportsItsSkeleton) {
    const std::string dir = test::scratchDir("gltf-flame");
    auto flame = FlameModel::fromArchive(test::tinyFlame(), "tiny.npz");
    ASSERT_TRUE(flame.ok()) << flame.error().message;
    // Expression 1 leaves the regressed root where it is and the jaw stays shut: there the
    // skeleton is exact (it leaves out pose correctives and the joints' shift with expression).
    MotionSequence motion(6);
    for (int t = 0; t < 6; ++t) {
        motion.data()(t, 1) = 0.3f * float(t);
        motion.data()(t, kRotationOffset) = 0.1f * float(t);
        motion.data()(t, kRotationOffset + 1) = -0.05f * float(t);
    }
    auto summary = writeGltf(dir + "/take.glb", motion, **flame);
    ASSERT_TRUE(summary.ok()) << summary.error().message;
    EXPECT_FALSE(summary->exactSkin);
    EXPECT_EQ(summary->joints, test::kJ);
    const tg::Model m = load(dir + "/take.glb");
    EXPECT_EQ(m.nodes[1].name, "root");
    for (int t : {2, 5})
        EXPECT_LT(maxError(poseFromGltf(m, t), (*flame)->pose(motion, t)), 2e-6) << t;
}

TEST(GltfExport, BadInputIsANamedError) {
    const std::string dir = test::scratchDir("gltf-bad");
    const ProxyHead face;
    auto empty = writeGltf(dir + "/empty.glb", MotionSequence(), face);
    ASSERT_FALSE(empty.ok());
    EXPECT_NE(empty.error().message.find("empty.glb"), std::string::npos);
    MotionSequence nan = performance(4, 1);
    nan.data()(2, 7) = std::nanf("");
    auto bad = writeGltf(dir + "/nan.glb", nan, face);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("nan.glb"), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(dir + "/nan.glb"));
    auto unwritable = writeGltf(dir + "/no/such/folder/take.glb", performance(4, 1), face);
    ASSERT_FALSE(unwritable.ok());
    EXPECT_EQ(unwritable.error().code, ErrorCode::Io);
}

// The Khronos validator (npm gltf-validator, installed by scripts/install-deps) on a .glb and a
// .gltf of the proxy head.
TEST(GltfExport, KhronosValidatorFindsNoErrors) {
    if (!std::filesystem::exists(kValidator + "/node_modules/gltf-validator"))
        GTEST_SKIP() << "the Khronos glTF validator is not installed: run scripts/install-deps "
                        "(npm ci in tests/tools/gltf-validator)";
    const std::string dir = test::scratchDir("gltf-validator");
    const ProxyHead face;
    for (const char* name : {"take.glb", "take.gltf"}) {
        const std::string path = dir + "/" + name;
        ASSERT_TRUE(writeGltf(path, performance(30, 5), face).ok());
        const std::string cmd = "node '" + kValidator + "/validate.cjs' '" + path + "' 2>&1";
        FILE* pipe = popen(cmd.c_str(), "r");
        ASSERT_NE(pipe, nullptr);
        std::string out;
        char buf[512];
        while (fgets(buf, sizeof buf, pipe))
            out += buf;
        const int status = pclose(pipe);
        EXPECT_EQ(status, 0) << out;
        EXPECT_NE(out.find(": 0 errors, 0 warnings"), std::string::npos) << out;
    }
}

}  // namespace
}  // namespace ls
