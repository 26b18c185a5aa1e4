#include "core/interchange/gltfexport.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include <tiny_gltf.h>

#include "core/base/fileio.h"

namespace ls {

namespace {

namespace tg = tinygltf;

// glTF's numeric constants (the specification's accessor.componentType, bufferView.target).
constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;
constexpr int kUnsignedShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
constexpr int kUnsignedInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
constexpr int kArrayBuffer = TINYGLTF_TARGET_ARRAY_BUFFER;
constexpr int kElementArrayBuffer = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;

// Appends views and accessors to the model's single buffer.
class BufferWriter {
public:
    explicit BufferWriter(tg::Model& model) : m_model(model) { m_model.buffers.emplace_back(); }

    // An accessor over `count` elements of `type` (TINYGLTF_TYPE_*), `components` values each,
    // of `componentType`; with min/max per component when `bounds` (floats only).
    template <typename T>
    int accessor(const std::vector<T>& values, int componentType, int type, int components,
                 int target, bool bounds, const std::string& name = {}) {
        std::vector<unsigned char>& data = m_model.buffers[0].data;
        while (data.size() % 4 != 0)
            data.push_back(0);
        tg::BufferView view;
        view.buffer = 0;
        view.byteOffset = data.size();
        view.byteLength = values.size() * sizeof(T);
        view.target = target;
        const auto* bytes = reinterpret_cast<const unsigned char*>(values.data());
        data.insert(data.end(), bytes, bytes + view.byteLength);
        m_model.bufferViews.push_back(view);

        tg::Accessor a;
        a.bufferView = int(m_model.bufferViews.size()) - 1;
        a.componentType = componentType;
        a.type = type;
        a.count = values.size() / size_t(components);
        a.name = name;
        if (bounds) {
            a.minValues.assign(size_t(components), std::numeric_limits<double>::infinity());
            a.maxValues.assign(size_t(components), -std::numeric_limits<double>::infinity());
            for (size_t i = 0; i < values.size(); ++i) {
                const size_t c = i % size_t(components);
                a.minValues[c] = std::min(a.minValues[c], double(values[i]));
                a.maxValues[c] = std::max(a.maxValues[c], double(values[i]));
            }
        }
        m_model.accessors.push_back(a);
        return int(m_model.accessors.size()) - 1;
    }

private:
    tg::Model& m_model;
};

std::vector<float> flatten(const Vertices& v) {
    return std::vector<float>(v.data(), v.data() + v.size());
}

// Unit quaternion (x, y, z, w) of an axis-angle vector.
std::array<float, 4> quaternion(const float* axisAngle) {
    const double x = axisAngle[0], y = axisAngle[1], z = axisAngle[2];
    const double angle = std::sqrt(x * x + y * y + z * z);
    if (angle < 1e-12)
        return {0.0f, 0.0f, 0.0f, 1.0f};
    const double s = std::sin(0.5 * angle) / angle;
    std::array<double, 4> q = {x * s, y * s, z * s, std::cos(0.5 * angle)};
    std::array<float, 4> f;
    double norm = 0;
    for (int i = 0; i < 4; ++i) {
        f[size_t(i)] = float(q[size_t(i)]);
        norm += double(f[size_t(i)]) * double(f[size_t(i)]);
    }
    norm = std::sqrt(norm);
    for (float& c : f)
        c = float(double(c) / norm);
    return f;
}

tg::Value stringValue(const std::string& s) {
    return tg::Value(s);
}

}  // namespace

Result<std::string> gltfBytes(const MotionSequence& motion, const FaceModel& face, bool binary,
                              const std::string& name, const GltfExportOptions& options,
                              GltfExportSummary* summary) {
    if (motion.empty())
        return makeError(ErrorCode::Value, name + ": the performance has no frames");
    LS_TRY(motion.checkFinite(name));
    const FaceSkeleton skeleton = face.skeleton();
    const int n = face.vertexCount();
    const int joints = int(skeleton.joints.size());
    if (joints == 0 || skeleton.influenceJoints.rows() != n ||
        skeleton.influenceWeights.rows() != n)
        return makeError(ErrorCode::Internal, name + ": face '" + face.name() +
                                                  "' has no skeleton for its " + std::to_string(n) +
                                                  " vertices");

    tg::Model model;
    model.asset.version = "2.0";
    model.asset.generator = options.generator;
    tg::Value::Object assetExtras = {{"face", stringValue(face.name())},
                                     {"fps", tg::Value(motion.fps())},
                                     {"frames", tg::Value(motion.frames())}};
    if (!options.provenanceJson.empty())
        assetExtras["provenance"] = stringValue(options.provenanceJson);
    model.asset.extras = tg::Value(assetExtras);
    BufferWriter buffer(model);

    // The expression components the performance uses become morph targets.
    const MotionMatrix& m = motion.data();
    std::vector<int> used;
    std::vector<Vertices> shapes;
    for (int k = 0; k < kExpressionDims; ++k) {
        const float coefficient = m.col(k).cwiseAbs().maxCoeff();
        if (coefficient == 0.0f)
            continue;
        Vertices shape = face.expressionShape(k);
        const double reach = double(coefficient) * double(shape.rowwise().norm().maxCoeff());
        if (reach < options.unusedBelowMetres)
            continue;
        used.push_back(k);
        shapes.push_back(std::move(shape));
    }

    // The mesh.
    tg::Primitive primitive;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    primitive.attributes["POSITION"] =
        buffer.accessor(flatten(face.neutral()), kFloat, TINYGLTF_TYPE_VEC3, 3, kArrayBuffer, true);
    primitive.attributes["NORMAL"] =
        buffer.accessor(flatten(vertexNormals(face.neutral(), face.triangles())), kFloat,
                        TINYGLTF_TYPE_VEC3, 3, kArrayBuffer, false);
    const VertexColors& colors = face.vertexColors();
    if (colors.rows() == n) {
        std::vector<float> c(colors.data(), colors.data() + colors.size());
        for (float& v : c)
            v = std::clamp(v, 0.0f, 1.0f);
        primitive.attributes["COLOR_0"] =
            buffer.accessor(c, kFloat, TINYGLTF_TYPE_VEC3, 3, kArrayBuffer, false);
    }
    std::vector<uint16_t> jointIds(size_t(n) * 4);
    std::vector<float> weights(size_t(n) * 4);
    for (int v = 0; v < n; ++v) {
        // Influences with weight first; a slot without weight names joint 0, as glTF asks.
        size_t slot = size_t(v) * 4;
        for (int i = 0; i < 4; ++i)
            if (skeleton.influenceWeights(v, i) != 0.0f) {
                jointIds[slot] = uint16_t(skeleton.influenceJoints(v, i));
                weights[slot++] = skeleton.influenceWeights(v, i);
            }
    }
    primitive.attributes["JOINTS_0"] =
        buffer.accessor(jointIds, kUnsignedShort, TINYGLTF_TYPE_VEC4, 4, kArrayBuffer, false);
    primitive.attributes["WEIGHTS_0"] =
        buffer.accessor(weights, kFloat, TINYGLTF_TYPE_VEC4, 4, kArrayBuffer, false);
    const Triangles& tris = face.triangles();
    if (n <= 65535) {
        std::vector<uint16_t> idx(tris.data(), tris.data() + tris.size());
        primitive.indices = buffer.accessor(idx, kUnsignedShort, TINYGLTF_TYPE_SCALAR, 1,
                                            kElementArrayBuffer, false);
    } else {
        std::vector<uint32_t> idx(tris.data(), tris.data() + tris.size());
        primitive.indices =
            buffer.accessor(idx, kUnsignedInt, TINYGLTF_TYPE_SCALAR, 1, kElementArrayBuffer, false);
    }
    tg::Value::Array targetNames;
    for (size_t t = 0; t < used.size(); ++t) {
        primitive.targets.push_back(
            {{"POSITION", buffer.accessor(flatten(shapes[t]), kFloat, TINYGLTF_TYPE_VEC3, 3,
                                          kArrayBuffer, true)}});
        targetNames.push_back(stringValue(face.expressionName(used[t])));
    }
    shapes.clear();

    tg::Material material;
    material.name = "skin";
    material.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.8;
    model.materials.push_back(material);
    primitive.material = 0;

    tg::Mesh mesh;
    mesh.name = face.name();
    mesh.primitives.push_back(primitive);
    if (!used.empty()) {
        mesh.weights.assign(used.size(), 0.0);
        mesh.extras = tg::Value(tg::Value::Object{{"targetNames", tg::Value(targetNames)}});
    }
    model.meshes.push_back(mesh);

    // Nodes: the skinned mesh at the scene root, then the joints in the skeleton's order.
    tg::Node meshNode;
    meshNode.name = "listener";
    meshNode.mesh = 0;
    meshNode.skin = 0;
    model.nodes.push_back(meshNode);
    tg::Scene scene;
    scene.name = "listener";
    scene.nodes.push_back(0);
    const int firstJoint = 1;
    tg::Skin skin;
    skin.name = "face";
    std::vector<float> inverseBind;
    for (int j = 0; j < joints; ++j) {
        const FaceJoint& fj = skeleton.joints[size_t(j)];
        tg::Node node;
        node.name = fj.name;
        Eigen::Vector3f local = fj.origin;
        if (fj.parent >= 0) {
            local -= skeleton.joints[size_t(fj.parent)].origin;
            model.nodes[size_t(firstJoint + fj.parent)].children.push_back(firstJoint + j);
        } else {
            scene.nodes.push_back(firstJoint + j);
        }
        node.translation = {double(local.x()), double(local.y()), double(local.z())};
        model.nodes.push_back(node);
        skin.joints.push_back(firstJoint + j);
        // Column-major translation by -origin.
        const float ibm[16] = {
            1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -fj.origin.x(), -fj.origin.y(), -fj.origin.z(), 1};
        inverseBind.insert(inverseBind.end(), ibm, ibm + 16);
    }
    for (int j = 0; j < joints; ++j)
        if (skeleton.joints[size_t(j)].parent < 0) {
            skin.skeleton = firstJoint + j;
            break;
        }
    skin.inverseBindMatrices =
        buffer.accessor(inverseBind, kFloat, TINYGLTF_TYPE_MAT4, 16, 0, false);
    model.skins.push_back(skin);
    model.scenes.push_back(scene);
    model.defaultScene = 0;

    // The animation.
    const int frames = motion.frames();
    std::vector<float> times(static_cast<size_t>(frames));
    for (int t = 0; t < frames; ++t)
        times[size_t(t)] = float(double(t) / motion.fps());
    tg::Animation animation;
    animation.name = "performance";
    const int input = buffer.accessor(times, kFloat, TINYGLTF_TYPE_SCALAR, 1, 0, true);
    auto addChannel = [&](int output, int node, const std::string& path) {
        tg::AnimationSampler sampler;
        sampler.input = input;
        sampler.output = output;
        sampler.interpolation = "LINEAR";
        animation.samplers.push_back(sampler);
        tg::AnimationChannel channel;
        channel.sampler = int(animation.samplers.size()) - 1;
        channel.target_node = node;
        channel.target_path = path;
        animation.channels.push_back(channel);
    };
    if (!used.empty()) {
        std::vector<float> w(size_t(frames) * used.size());
        for (int t = 0; t < frames; ++t)
            for (size_t k = 0; k < used.size(); ++k)
                w[size_t(t) * used.size() + k] = m(t, used[k]);
        addChannel(buffer.accessor(w, kFloat, TINYGLTF_TYPE_SCALAR, 1, 0, false), 0, "weights");
    }
    for (int j = 0; j < joints; ++j) {
        const JointDrive drive = skeleton.joints[size_t(j)].drive;
        if (drive == JointDrive::None)
            continue;
        const int column = drive == JointDrive::Head ? kRotationOffset : kJawOffset;
        std::vector<float> q(size_t(frames) * 4);
        for (int t = 0; t < frames; ++t) {
            const std::array<float, 4> r = quaternion(m.row(t).data() + column);
            std::copy(r.begin(), r.end(), q.begin() + std::ptrdiff_t(t) * 4);
        }
        addChannel(buffer.accessor(q, kFloat, TINYGLTF_TYPE_VEC4, 4, 0, false), firstJoint + j,
                   "rotation");
    }
    model.animations.push_back(animation);
    model.buffers[0].data.resize((model.buffers[0].data.size() + 3) / 4 * 4, 0);

    std::ostringstream out;
    tg::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&model, out, false, binary))
        return makeError(ErrorCode::Io, name + ": tinygltf could not serialise the glTF");
    std::string bytes = out.str();
    if (summary) {
        summary->frames = frames;
        summary->morphTargets = int(used.size());
        summary->joints = joints;
        summary->bytes = bytes.size();
        summary->exactSkin = skeleton.exact;
    }
    return bytes;
}

Result<GltfExportSummary> writeGltf(const std::string& path, const MotionSequence& motion,
                                    const FaceModel& face, const GltfExportOptions& options) {
    std::string ext = path.size() >= 5 ? path.substr(path.size() - 5) : std::string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    const bool binary = ext != ".gltf";
    GltfExportSummary summary;
    LS_ASSIGN_OR_RETURN(std::string bytes,
                        gltfBytes(motion, face, binary, path, options, &summary));
    LS_TRY(writeFileAtomic(path, bytes));
    return summary;
}

}  // namespace ls
