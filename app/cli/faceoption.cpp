#include "app/cli/faceoption.h"

#include "core/face/flamemodel.h"
#include "core/face/proxyhead.h"

namespace ls::cli {

Result<std::unique_ptr<FaceModel>> loadFaceOption(const std::string& face) {
    if (face == "proxy")
        return std::unique_ptr<FaceModel>(std::make_unique<ProxyHead>());
    LS_ASSIGN_OR_RETURN(auto flame, FlameModel::load(face));
    return std::unique_ptr<FaceModel>(std::move(flame));
}

}  // namespace ls::cli
