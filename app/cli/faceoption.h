#pragma once

#include <memory>
#include <string>

#include "core/base/result.h"
#include "core/face/facemodel.h"

namespace ls::cli {

// The face a `--face` option names: "proxy" (the built-in head) or a FLAME .npz (errors of
// FlameModel::load, naming the file).
Result<std::unique_ptr<FaceModel>> loadFaceOption(const std::string& face);

}  // namespace ls::cli
