#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "core/base/json.h"
#include "core/base/npz.h"
#include "core/base/result.h"
#include "core/model/modelconfig.h"
#include "core/motion/normstats.h"

namespace ls {

namespace nn {
struct ModelState;
}

inline constexpr int kBundleFormatVersion = 1;

// One trained model in one file (docs/model.md, "Model bundle"): config, normalisation stats,
// VQ-VAE, predictor, a pairing hash and provenance. The file is a zip (npz layout) of float32
// arrays plus a JSON member, so numpy can read it too.
class ModelBundle final {
public:
    ~ModelBundle();
    ModelBundle(const ModelBundle&) = delete;
    ModelBundle& operator=(const ModelBundle&) = delete;

    // A freshly initialised (untrained) model of `config`, seeded, in inference mode.
    static std::shared_ptr<ModelBundle> create(const ModelConfig& config, uint64_t seed);
    // Loads and verifies. Errors name the file: not a bundle / truncated (Format), another
    // format version (Unsupported), a tensor missing or of the wrong shape for the stored
    // config (Shape), weights that do not hash to the stored value (Format: corrupted), or a
    // predictor trained against another VQ-VAE (Mismatch).
    static Result<std::shared_ptr<ModelBundle>> load(const std::string& path);
    // The same from the bytes of a bundle file (the fuzzer); `name` stands for the file.
    static Result<std::shared_ptr<ModelBundle>> parse(const uint8_t* data, size_t size,
                                                      const std::string& name);
    Status save(const std::string& path) const;

    const ModelConfig& config() const;
    const NormStats& listenerStats() const;
    const NormStats& speakerStats() const;
    const NormStats& audioStats() const;
    // Hex hash of the VQ-VAE weights, and the VQ-VAE hash the predictor was trained against.
    std::string vqHash() const;
    std::string predictorPairedWith() const;
    const Json& provenance() const;
    // Training progress: {"stage": "vq"|"predictor"|"done", "step": n, ...}; checkpoints are not
    // "done".
    const Json& trainingState() const;
    void setProvenance(Json provenance);
    // Sets the stored config's clip edges (docs/model.md, "Clip edges"): what generators made from
    // this bundle afterwards see beyond a clip's edges. The weights do not change.
    void setClipEdges(ClipEdges edges);
    // Sets the stored config's face sampling (factored codes: sampling.face_temperature_scale and
    // face_guidance_scale; docs/model.md, "Factored codes") for generators made afterwards; a
    // value < 0 keeps the bundle's. An error naming `where` for a bundle with one codebook or
    // a value out of range. The weights do not change.
    Status setFaceSampling(double temperatureScale, double guidanceScale, const std::string& where);
    int64_t vqParameterCount() const;
    int64_t predictorParameterCount() const;
    // The code the VQ-VAE gives a still listener at the training mean (zeros once normalised):
    // the most common code of an encoded span of it, ties to the lowest; -1 for NoVQ models.
    // What a clip's first windows see as their past with held clip edges (docs/model.md, "Clip
    // edges"). Computed on first use, and again after state() was taken for writing.
    int restCode() const;
    // A short id for display: "<name>-<first 8 hex of the VQ hash>".
    std::string id() const;

    nn::ModelState& state();
    const nn::ModelState& state() const;

private:
    explicit ModelBundle(std::unique_ptr<nn::ModelState> state);
    static Result<std::shared_ptr<ModelBundle>> fromArchive(const Result<NpzArchive>& archive,
                                                            const std::string& path);
    std::unique_ptr<nn::ModelState> m_state;
    static constexpr int kRestCodeUnknown = -2;
    mutable std::atomic<int> m_restCode{kRestCodeUnknown};
};

}  // namespace ls
