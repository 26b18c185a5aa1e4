// ModelBundle lives in nn/ because it (de)serialises torch modules; its header is torch-free.
#include "core/model/modelbundle.h"

#include <algorithm>
#include <cstring>
#include <sstream>

#include "core/base/npz.h"
#include "core/model/nn/modelstate.h"

namespace ls {

namespace nn {

ModelState::ModelState(const ModelConfig& c) : config(c) {
    vq = VqVae(c.vq);
    predictor = Predictor(c.predictor, c.vq.codebookSize, c.vq.faceCodes);
    listenerStats = NormStats::identity(kMotionChannels);
    speakerStats = NormStats::identity(kMotionChannels);
    audioStats = NormStats::identity(128);
}

std::vector<std::pair<std::string, torch::Tensor>> namedTensors(torch::nn::Module& module) {
    std::vector<std::pair<std::string, torch::Tensor>> out;
    for (const auto& p : module.named_parameters())
        out.emplace_back(p.key(), p.value());
    for (const auto& b : module.named_buffers())
        out.emplace_back(b.key(), b.value());
    std::sort(out.begin(), out.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    return out;
}

std::string tensorHash(torch::nn::Module& module) {
    uint64_t h = 1469598103934665603ull;
    auto mix = [&h](const void* data, size_t size) {
        const auto* p = static_cast<const uint8_t*>(data);
        for (size_t i = 0; i < size; ++i)
            h = (h ^ p[i]) * 1099511628211ull;
    };
    for (const auto& [name, tensor] : namedTensors(module)) {
        mix(name.data(), name.size());
        for (int64_t s : tensor.sizes())
            mix(&s, sizeof(s));
        const torch::Tensor t = tensor.detach().to(torch::kFloat32).contiguous();
        mix(t.data_ptr<float>(), size_t(t.numel()) * sizeof(float));
    }
    char hex[17];
    std::snprintf(hex, sizeof(hex), "%016llx", (unsigned long long)h);
    return hex;
}

}  // namespace nn

namespace {

constexpr const char* kBundleFormat = "listener-studio/model-bundle";

NpyArray tensorToNpy(const torch::Tensor& tensor) {
    const torch::Tensor t = tensor.detach().contiguous();
    std::vector<size_t> shape(t.sizes().begin(), t.sizes().end());
    if (t.scalar_type() == torch::kLong) {
        const int64_t* p = t.data_ptr<int64_t>();
        return NpyArray::fromInt64s(shape, std::vector<int64_t>(p, p + t.numel()));
    }
    const torch::Tensor f = t.to(torch::kFloat32);
    const float* p = f.data_ptr<float>();
    return NpyArray::fromFloats(shape, std::vector<float>(p, p + f.numel()));
}

NpyArray vectorToNpy(const Eigen::VectorXf& v) {
    return NpyArray::fromFloats({size_t(v.size())},
                                std::vector<float>(v.data(), v.data() + v.size()));
}

Status loadTensors(torch::nn::Module& module, const NpzArchive& archive, const std::string& prefix,
                   const std::string& path) {
    torch::NoGradGuard noGrad;
    for (auto& [name, tensor] : nn::namedTensors(module)) {
        const std::string key = prefix + name;
        auto it = archive.find(key);
        if (it == archive.end())
            return makeError(ErrorCode::Shape,
                             path + ": tensor '" + key +
                                 "' missing (a bundle of another configuration or version?)");
        const NpyArray& a = it->second;
        std::vector<size_t> expected(tensor.sizes().begin(), tensor.sizes().end());
        if (a.shape != expected) {
            NpyArray e;
            e.shape = expected;
            return makeError(ErrorCode::Shape,
                             path + ": tensor '" + key + "': expected shape " + e.shapeString() +
                                 " for the stored config, found " + a.shapeString());
        }
        if (!a.isNumeric())
            return makeError(ErrorCode::Format, path + ": tensor '" + key + "' is not numeric");
        if (tensor.scalar_type() == torch::kLong) {
            LS_ASSIGN_OR_RETURN(std::vector<int64_t> v, a.toInt64s());
            tensor.copy_(torch::from_blob(v.data(), tensor.sizes(), torch::kLong));
        } else {
            LS_ASSIGN_OR_RETURN(std::vector<float> v, a.toFloats());
            for (size_t i = 0; i < v.size(); ++i)
                if (!std::isfinite(v[i]))
                    return makeError(ErrorCode::Value,
                                     path + ": tensor '" + key + "' holds non-finite values");
            tensor.copy_(torch::from_blob(v.data(), tensor.sizes(), torch::kFloat32));
        }
    }
    return {};
}

Result<Eigen::VectorXf> statsVector(const NpzArchive& archive, const std::string& key, int dims,
                                    const std::string& path) {
    auto it = archive.find(key);
    if (it == archive.end())
        return makeError(ErrorCode::Shape, path + ": stats '" + key + "' missing");
    if (it->second.shape != std::vector<size_t>{size_t(dims)})
        return makeError(ErrorCode::Shape, path + ": stats '" + key + "': expected (" +
                                               std::to_string(dims) + ",), found " +
                                               it->second.shapeString());
    LS_ASSIGN_OR_RETURN(std::vector<float> v, it->second.toFloats());
    const bool isStd = key.size() >= 4 && key.compare(key.size() - 4, 4, "_std") == 0;
    for (float x : v)
        if (!std::isfinite(x) || (isStd && x <= 0))
            return makeError(ErrorCode::Value,
                             path + ": stats '" + key + "': expected finite values" +
                                 (isStd ? " > 0" : "") + ", found " + std::to_string(x));
    return Eigen::VectorXf(Eigen::Map<Eigen::VectorXf>(v.data(), dims));
}

}  // namespace

ModelBundle::ModelBundle(std::unique_ptr<nn::ModelState> state) : m_state(std::move(state)) {}
ModelBundle::~ModelBundle() = default;

std::shared_ptr<ModelBundle> ModelBundle::create(const ModelConfig& config, uint64_t seed) {
    torch::manual_seed(seed);
    auto state = std::make_unique<nn::ModelState>(config);
    state->predictorPairedWith = nn::tensorHash(*state->vq);
    // Inference mode by default (BatchNorm uses running stats); the trainer switches to train().
    state->vq->eval();
    state->predictor->eval();
    return std::shared_ptr<ModelBundle>(new ModelBundle(std::move(state)));
}

Status ModelBundle::save(const std::string& path) const {
    NpzArchive archive;
    nn::ModelState& s = *m_state;
    for (const auto& [name, t] : nn::namedTensors(*s.vq))
        archive["vq/" + name] = tensorToNpy(t);
    for (const auto& [name, t] : nn::namedTensors(*s.predictor))
        archive["predictor/" + name] = tensorToNpy(t);
    archive["stats/listener_mean"] = vectorToNpy(s.listenerStats.mean);
    archive["stats/listener_std"] = vectorToNpy(s.listenerStats.std);
    archive["stats/speaker_mean"] = vectorToNpy(s.speakerStats.mean);
    archive["stats/speaker_std"] = vectorToNpy(s.speakerStats.std);
    archive["stats/audio_mean"] = vectorToNpy(s.audioStats.mean);
    archive["stats/audio_std"] = vectorToNpy(s.audioStats.std);
    for (const auto& [name, bytes] : s.blobs) {
        NpyArray a;
        a.dtype = DType::UInt8;
        a.shape = {bytes.size()};
        a.bytes.assign(bytes.begin(), bytes.end());
        archive["blob/" + name] = std::move(a);
    }
    const Json meta = {{"format", kBundleFormat},
                       {"version", kBundleFormatVersion},
                       {"config", s.config.toJson()},
                       {"vq_hash", vqHash()},
                       {"predictor_paired_with", s.predictorPairedWith},
                       {"provenance", s.provenance},
                       {"training", s.training}};
    archive["meta"] = NpyArray::fromStrings({1}, {meta.dump()});
    return writeNpz(path, archive);
}

Result<std::shared_ptr<ModelBundle>> ModelBundle::load(const std::string& path) {
    return fromArchive(readNpz(path), path);
}

Result<std::shared_ptr<ModelBundle>> ModelBundle::parse(const uint8_t* data, size_t size,
                                                        const std::string& name) {
    return fromArchive(parseNpz(data, size, name), name);
}

Result<std::shared_ptr<ModelBundle>> ModelBundle::fromArchive(const Result<NpzArchive>& read,
                                                              const std::string& path) {
    if (!read.ok())
        return Error{
            read.error().code,
            read.error().message + " (expected a model bundle written by listener-cli train)"};
    const NpzArchive& archive = *read;
    auto metaIt = archive.find("meta");
    if (metaIt == archive.end() || metaIt->second.dtype != DType::Unicode ||
        metaIt->second.strings.size() != 1)
        return makeError(ErrorCode::Format, path + ": not a model bundle (no 'meta' member)");
    LS_ASSIGN_OR_RETURN(Json meta, parseJson(metaIt->second.strings[0], path + ": meta"));
    auto metaString = [&meta](const char* key) {
        auto it = meta.find(key);
        return it != meta.end() && it->is_string() ? it->get<std::string>() : std::string();
    };
    if (!meta.is_object() || metaString("format") != kBundleFormat)
        return makeError(ErrorCode::Format, path + ": not a model bundle (meta.format is not \"" +
                                                std::string(kBundleFormat) + "\")");
    const Json version = meta.value("version", Json());
    if (!version.is_number_integer() || version.get<int64_t>() != kBundleFormatVersion)
        return makeError(ErrorCode::Unsupported,
                         path + ": bundle format version " + version.dump() +
                             ", this build reads version " + std::to_string(kBundleFormatVersion));
    if (!meta.contains("config") || !meta["config"].is_object())
        return makeError(ErrorCode::Format, path + ": meta has no config");
    LS_ASSIGN_OR_RETURN(ModelConfig config,
                        ModelConfig::fromJson(meta["config"], path + ": config"));
    auto state = std::make_unique<nn::ModelState>(config);
    LS_TRY(loadTensors(*state->vq, archive, "vq/", path));
    LS_TRY(loadTensors(*state->predictor, archive, "predictor/", path));
    LS_ASSIGN_OR_RETURN(state->listenerStats.mean,
                        statsVector(archive, "stats/listener_mean", 56, path));
    LS_ASSIGN_OR_RETURN(state->listenerStats.std,
                        statsVector(archive, "stats/listener_std", 56, path));
    LS_ASSIGN_OR_RETURN(state->speakerStats.mean,
                        statsVector(archive, "stats/speaker_mean", 56, path));
    LS_ASSIGN_OR_RETURN(state->speakerStats.std,
                        statsVector(archive, "stats/speaker_std", 56, path));
    LS_ASSIGN_OR_RETURN(state->audioStats.mean,
                        statsVector(archive, "stats/audio_mean", 128, path));
    LS_ASSIGN_OR_RETURN(state->audioStats.std, statsVector(archive, "stats/audio_std", 128, path));
    for (const auto& [name, a] : archive)
        if (name.rfind("blob/", 0) == 0)
            state->blobs[name.substr(5)] = std::string(a.bytes.begin(), a.bytes.end());
    state->provenance = meta.contains("provenance") && meta["provenance"].is_object()
                            ? meta["provenance"]
                            : Json::object();
    state->training = meta.contains("training") && meta["training"].is_object() ? meta["training"]
                                                                                : Json::object();
    state->predictorPairedWith = metaString("predictor_paired_with");
    const std::string stored = metaString("vq_hash");
    const std::string actual = nn::tensorHash(*state->vq);
    if (stored != actual)
        return makeError(
            ErrorCode::Format,
            path + ": VQ-VAE weights do not match their stored hash (file corrupted?)");
    if (state->predictorPairedWith != actual)
        return makeError(ErrorCode::Mismatch,
                         path + ": the predictor was trained against VQ-VAE " +
                             state->predictorPairedWith + " but the bundle's VQ-VAE is " + actual +
                             "; use the bundle they came from, or train a new model");
    state->vq->eval();
    state->predictor->eval();
    return std::shared_ptr<ModelBundle>(new ModelBundle(std::move(state)));
}

void ModelBundle::setClipEdges(ClipEdges edges) {
    m_state->config.clipEdges = edges;
}

Status ModelBundle::setFaceSampling(double temperatureScale, double guidanceScale,
                                    const std::string& where) {
    if (temperatureScale < 0 && guidanceScale < 0)
        return {};
    ModelConfig c = m_state->config;
    if (c.vq.faceCodes <= 0)
        return makeError(ErrorCode::InvalidArgument,
                         where + ": model " + id() +
                             " has one codebook; the face's temperature and guidance apply to "
                             "factored codes (vq.face_codes)");
    if (temperatureScale >= 0)
        c.faceTemperatureScale = temperatureScale;
    if (guidanceScale >= 0)
        c.faceGuidanceScale = guidanceScale;
    LS_TRY(c.validate(where));
    m_state->config = std::move(c);
    return {};
}

const ModelConfig& ModelBundle::config() const {
    return m_state->config;
}
const NormStats& ModelBundle::listenerStats() const {
    return m_state->listenerStats;
}
const NormStats& ModelBundle::speakerStats() const {
    return m_state->speakerStats;
}
const NormStats& ModelBundle::audioStats() const {
    return m_state->audioStats;
}
std::string ModelBundle::vqHash() const {
    return nn::tensorHash(*m_state->vq);
}
std::string ModelBundle::predictorPairedWith() const {
    return m_state->predictorPairedWith;
}
const Json& ModelBundle::provenance() const {
    return m_state->provenance;
}
const Json& ModelBundle::trainingState() const {
    return m_state->training;
}
void ModelBundle::setProvenance(Json provenance) {
    m_state->provenance = std::move(provenance);
}
int64_t ModelBundle::vqParameterCount() const {
    return nn::parameterCount(*m_state->vq);
}
int64_t ModelBundle::predictorParameterCount() const {
    return nn::parameterCount(*m_state->predictor);
}
std::string ModelBundle::id() const {
    return m_state->config.name + "-" + vqHash().substr(0, 8);
}
nn::ModelState& ModelBundle::state() {
    m_restCode.store(kRestCodeUnknown);  // the weights may change
    return *m_state;
}

int ModelBundle::restCode() const {
    int code = m_restCode.load();
    if (code != kRestCodeUnknown)
        return code;
    if (m_state->config.predictor.noVq) {
        code = -1;
    } else {
        // Idempotent: threads that race here compute the same code.
        c10::InferenceMode inference;
        nn::VqVae vq = m_state->vq;
        const torch::Tensor indices =
            vq->encodeIndices(torch::zeros({1, m_state->config.vq.spanFrames, nn::kMotionChannels}))
                .flatten()
                .contiguous();
        std::vector<int> count(size_t(m_state->config.vq.codebookSize), 0);
        const int64_t* id = indices.data_ptr<int64_t>();
        for (int64_t i = 0; i < indices.numel(); ++i)
            ++count[size_t(id[i])];
        code = int(std::max_element(count.begin(), count.end()) - count.begin());
    }
    m_restCode.store(code);
    return code;
}
const nn::ModelState& ModelBundle::state() const {
    return *m_state;
}

}  // namespace ls
