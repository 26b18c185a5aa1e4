#include "core/session/sessionexport.h"

#include <cmath>
#include <filesystem>

#include "core/base/fileio.h"
#include "core/base/json.h"
#include "core/base/npyarray.h"
#include "core/interchange/arkitcsv.h"
#include "core/model/modelconfig.h"
#include "core/motion/flamejson.h"
#include "core/session/trackjson.h"

namespace fs = std::filesystem;

namespace ls {

namespace {

std::string fileName(const std::string& path) {
    return path.empty() ? std::string() : fs::path(path).filename().string();
}

}  // namespace

std::string sessionProvenanceJson(Session& session, const std::string& face) {
    Json tokens = Json::array(), probabilities = Json::array(), pins = Json::array();
    Json temperature = Json::array(), topP = Json::array(), guidance = Json::array();
    for (int k = 0; k < session.windowCount(); ++k) {
        const TokenEntry& e = session.tokens()[size_t(k)];
        tokens.push_back(e.code);
        probabilities.push_back(std::round(double(e.probability) * 1e4) / 1e4);
        if (e.pinned)
            pins.push_back(k);
        temperature.push_back(session.sampling(k).temperature);
        topP.push_back(session.sampling(k).topP);
        guidance.push_back(session.sampling(k).guidance);
    }
    const ClipSources& c = session.clip().sources;
    Json j = {{"generator", "listener-studio 0.1.0"},
              {"model", session.bundle().id()},
              {"model_file", fileName(session.modelPath())},
              {"audio", fileName(c.audio.empty() ? c.video : c.audio)},
              {"video", fileName(c.video)},
              {"speaker_motion", fileName(c.speakerMotion)},
              {"face", face == "proxy" ? face : fileName(face)},
              {"project_seed", session.seed()},
              {"window_frames", kWindowFrames},
              {"tokens", tokens},
              {"probabilities", probabilities},
              {"pins", pins},
              {"temperature", temperature},
              {"top_p", topP},
              {"guidance", guidance}};
    // Steered windows and intensity ranges, when there are any.
    std::vector<std::array<double, kIntents>> steer;
    for (int k = 0; k < session.windowCount(); ++k)
        steer.push_back(session.sampling(k).steer);
    if (Json st = steeringJson(steer); !st.is_null())
        j["steer"] = st;
    if (!session.adjustments().empty())
        j["adjustments"] = adjustmentsJson(session.adjustments());
    if (const Json faceSampling = session.bundle().config().faceSamplingJson();
        !faceSampling.is_null())
        j.update(faceSampling);  // factored codes, as generate
    return j.dump();
}

Status exportFlameJson(Session& session, const std::string& path, const std::string& face) {
    return writeFlameJson(path,
                          FlameSequence{session.motion(), sessionProvenanceJson(session, face)});
}

Status exportL2LNpy(Session& session, const std::string& path) {
    const MotionSequence& m = session.motion();
    LS_TRY(m.checkFinite(path));
    std::vector<float> values(size_t(m.frames()) * kDecaDims, 0.0f);
    for (int t = 0; t < m.frames(); ++t)
        for (int c = 0; c < kMotionDims; ++c)
            values[size_t(t) * kDecaDims + size_t(c)] = m.data()(t, c);
    const NpyArray array = NpyArray::fromFloats({1, size_t(m.frames()), size_t(kDecaDims)}, values);
    return writeNpy(path, array);
}

Result<GltfExportSummary> exportGltf(Session& session, const std::string& path,
                                     const FaceModel& face, const std::string& faceSource) {
    GltfExportOptions options;
    options.provenanceJson = sessionProvenanceJson(session, faceSource);
    return writeGltf(path, session.motion(), face, options);
}

Status exportLiveLinkCsv(Session& session, const std::string& path, const FaceModel& face) {
    return writeLiveLinkCsv(path, session.motion(), face);
}

}  // namespace ls
