#pragma once

// Face-model test doubles shared by the tracker's and the interchange's tests.
#include <string>
#include <vector>

#include "core/face/facemodel.h"

namespace ls::test {

// A face that forwards everything to another one; the doubles below change one thing each.
class ForwardingFace : public FaceModel {
public:
    explicit ForwardingFace(const FaceModel& f) : m_f(f) {}
    std::string name() const override { return m_f.name(); }
    int vertexCount() const override { return m_f.vertexCount(); }
    const Triangles& triangles() const override { return m_f.triangles(); }
    const VertexColors& vertexColors() const override { return m_f.vertexColors(); }
    const Vertices& neutral() const override { return m_f.neutral(); }
    void pose(const float* frame, Vertices& out) const override { m_f.pose(frame, out); }
    const std::vector<SurfacePoint>& landmarks() const override { return m_f.landmarks(); }
    FaceSkeleton skeleton() const override { return m_f.skeleton(); }

private:
    const FaceModel& m_f;
};

// Another face under another name (not its type): code that treats the proxy head specially
// takes the general path for it.
class Renamed final : public ForwardingFace {
public:
    using ForwardingFace::ForwardingFace;
    std::string name() const override { return "renamed"; }
};

}  // namespace ls::test
