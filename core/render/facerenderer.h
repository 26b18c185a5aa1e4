#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "core/base/image.h"
#include "core/base/result.h"
#include "core/face/facemodel.h"

namespace ls {

struct RenderSettings {
    int width = 512;
    int height = 512;
    Eigen::Vector3f background{0.30f, 0.30f, 0.32f};  // RGB in [0, 1]
};

// Offscreen VTK rendering of one FaceModel's posed meshes: a fixed perspective camera framing
// the neutral head from the front (crown to 1.6 head widths below it), three-point lighting, a
// neutral skin material with slight specular, the model's vertex colours, no MSAA (STACK.md).
// The pipeline is built once; each frame updates the points and normals in place.
// Needs an X display (Xvfb in tests). Not thread-safe; use one renderer per thread.
class FaceRenderer final {
public:
    // `face` must outlive the renderer. InvalidArgument for a size outside 16..4096 or an empty
    // mesh; Unsupported when no X display can be opened (the message says to run under Xvfb).
    static Result<std::unique_ptr<FaceRenderer>> create(const FaceModel& face,
                                                        const RenderSettings& settings);
    ~FaceRenderer();

    const RenderSettings& settings() const;
    // Renders posed vertices (face.vertexCount() x 3) to an opaque image (alpha 255) of the
    // settings' size; InvalidArgument on a wrong row count.
    Result<RgbaImage> render(const Vertices& vertices);
    // Poses frame `frame` (56 floats) with the face model and renders it.
    Result<RgbaImage> renderFrame(const float* frame);

private:
    FaceRenderer();
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

// PNG files of renders: core/plot/png.h.

}  // namespace ls
