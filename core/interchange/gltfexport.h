#pragma once

#include <string>

#include "core/base/result.h"
#include "core/face/facemodel.h"
#include "core/motion/motionsequence.h"

namespace ls {

// A listener performance as glTF 2.0 (docs/formats.md, "glTF 2.0"): the face as one skinned
// mesh with a morph target per expression component the performance uses (target names in
// mesh.extras.targetNames), the face's skeleton (FaceModel::skeleton) with the head and jaw
// rotations as node animation, and one animation, "performance", holding every frame at the
// motion's rate (LINEAR samplers: the `weights` channel and one rotation channel per driven
// joint). Written with Debian's tinygltf.
struct GltfExportOptions {
    // Recorded as asset.generator.
    std::string generator = "listener-studio 0.1.0";
    // Provenance JSON text (sessionProvenanceJson), stored verbatim as the string
    // asset.extras.provenance; nothing when empty.
    std::string provenanceJson;
    // A component is left out when its largest displacement times its largest coefficient in
    // the performance stays below this many metres.
    double unusedBelowMetres = 1e-6;
};

struct GltfExportSummary {
    int frames = 0;
    int morphTargets = 0;
    int joints = 0;
    size_t bytes = 0;
    // False where the face's skeleton approximates its rig (FaceSkeleton::approximation).
    bool exactSkin = true;
};

// The file's bytes: binary glTF (.glb) when `binary`, else glTF JSON with the buffer embedded
// as a data URI. Value error naming `name` for an empty or non-finite motion.
Result<std::string> gltfBytes(const MotionSequence& motion, const FaceModel& face, bool binary,
                              const std::string& name, const GltfExportOptions& options = {},
                              GltfExportSummary* summary = nullptr);

// Writes `path` atomically: .gltf gives glTF JSON, any other extension (.glb) binary glTF.
Result<GltfExportSummary> writeGltf(const std::string& path, const MotionSequence& motion,
                                    const FaceModel& face, const GltfExportOptions& options = {});

}  // namespace ls
