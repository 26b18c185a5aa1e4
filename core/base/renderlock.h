#pragma once

#include <mutex>

namespace ls {

// VTK does not promise thread safety, and the studio renders on two threads: its 3D view on the
// GUI thread and offscreen FaceRenderers on workers (video export, codebook thumbnails), each
// with its own GL context. Every VTK render in the program holds this lock, so no two VTK
// pipelines execute at once (the cost: the GUI waits at most one offscreen frame). Header-only so
// that widgets/mesh shares it without linking a core library; one instance per program (an inline
// function's static).
inline std::mutex& vtkRenderMutex() {
    static std::mutex m;
    return m;
}

}  // namespace ls
