#pragma once

#include <string>

#include "core/base/result.h"
#include "core/face/facemodel.h"
#include "core/interchange/gltfexport.h"
#include "core/session/session.h"

namespace ls {

// Provenance written with an export: model id, clip files, seeds, tokens, pins, sampling.
std::string sessionProvenanceJson(Session& session, const std::string& face = "proxy");

// The listener performance as FLAME sequence JSON (docs/formats.md), written atomically.
Status exportFlameJson(Session& session, const std::string& path,
                       const std::string& face = "proxy");

// The listener performance as an L2L-layout array: float32 (1, frames, 184), the 56 motion
// columns followed by 128 zero detail columns, as in p*_list_faces_clean_deca.npy.
Status exportL2LNpy(Session& session, const std::string& path);

// The listener performance as glTF 2.0 on `face` (core/interchange/gltfexport.h): binary .glb,
// or glTF JSON for a .gltf path; the provenance goes into asset.extras. `faceSource` is what
// the project records as the face ("proxy" or the FLAME file).
Result<GltfExportSummary> exportGltf(Session& session, const std::string& path,
                                     const FaceModel& face,
                                     const std::string& faceSource = "proxy");

// The listener performance as an ARKit / Live Link Face CSV take on `face`
// (core/interchange/arkitcsv.h).
Status exportLiveLinkCsv(Session& session, const std::string& path, const FaceModel& face);

}  // namespace ls
