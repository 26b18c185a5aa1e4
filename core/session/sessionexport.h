#pragma once

#include <string>

#include "core/base/result.h"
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

}  // namespace ls
