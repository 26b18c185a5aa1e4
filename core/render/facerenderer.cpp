#include "core/render/facerenderer.h"

#include "core/base/renderlock.h"
#include "core/render/x11display.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkLight.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

namespace ls {

struct FaceRenderer::Impl {
    const FaceModel* face = nullptr;
    RenderSettings settings;
    vtkSmartPointer<vtkRenderWindow> window;
    vtkSmartPointer<vtkRenderer> renderer;
    vtkSmartPointer<vtkPolyData> poly;
    vtkSmartPointer<vtkFloatArray> points;   // vertices x 3, updated in place per frame
    vtkSmartPointer<vtkFloatArray> normals;  // vertices x 3, updated in place per frame
    vtkSmartPointer<vtkUnsignedCharArray> pixels;
    Vertices posed;
    void* display = nullptr;  // our X connection, handed to VTK; closed after the window

    ~Impl() {
        window = nullptr;
        renderer = nullptr;
        closeX11Display(display);
    }
};

namespace {

void addLight(vtkRenderer* renderer, const Eigen::Vector3f& focal, const Eigen::Vector3f& dir,
              double intensity, const Eigen::Vector3f& colour) {
    vtkNew<vtkLight> light;
    light->SetLightTypeToSceneLight();
    light->SetPositional(false);
    light->SetFocalPoint(focal.x(), focal.y(), focal.z());
    const Eigen::Vector3f p = focal + dir.normalized();
    light->SetPosition(p.x(), p.y(), p.z());
    light->SetIntensity(intensity);
    light->SetColor(colour.x(), colour.y(), colour.z());
    renderer->AddLight(light);
}

}  // namespace

FaceRenderer::FaceRenderer() : m_impl(std::make_unique<Impl>()) {}
FaceRenderer::~FaceRenderer() = default;

Result<std::unique_ptr<FaceRenderer>> FaceRenderer::create(const FaceModel& face,
                                                           const RenderSettings& settings) {
    if (settings.width < 16 || settings.height < 16 || settings.width > 4096 ||
        settings.height > 4096)
        return makeError(ErrorCode::InvalidArgument,
                         "render settings: expected a size in 16..4096, found " +
                             std::to_string(settings.width) + "x" +
                             std::to_string(settings.height));
    if (face.vertexCount() <= 0 || face.triangles().rows() <= 0)
        return makeError(ErrorCode::InvalidArgument, face.name() + ": the face mesh is empty");
    // VTK's X window aborts the process when it cannot open a display: open it ourselves.
    void* display = openX11Display();
    if (!display)
        return makeError(ErrorCode::Unsupported,
                         "offscreen rendering needs an X display (OpenGL through GLX); none "
                         "could be opened: run under Xvfb, e.g. xvfb-run -a");

    std::unique_ptr<FaceRenderer> r(new FaceRenderer());
    Impl& d = *r->m_impl;
    d.display = display;
    d.face = &face;
    d.settings = settings;
    const int n = face.vertexCount();

    d.points = vtkSmartPointer<vtkFloatArray>::New();
    d.points->SetNumberOfComponents(3);
    d.points->SetNumberOfTuples(n);
    std::memcpy(d.points->GetPointer(0), face.neutral().data(), sizeof(float) * size_t(n) * 3);
    vtkNew<vtkPoints> pts;
    pts->SetData(d.points);

    const Triangles& tris = face.triangles();
    vtkNew<vtkIdTypeArray> conn;
    conn->SetNumberOfTuples(tris.rows() * 3);
    for (Eigen::Index t = 0; t < tris.rows(); ++t)
        for (int k = 0; k < 3; ++k)
            conn->SetValue(t * 3 + k, tris(t, k));
    vtkNew<vtkIdTypeArray> offsets;
    offsets->SetNumberOfTuples(tris.rows() + 1);
    for (Eigen::Index t = 0; t <= tris.rows(); ++t)
        offsets->SetValue(t, t * 3);
    vtkNew<vtkCellArray> cells;
    cells->SetData(offsets, conn);

    vtkNew<vtkUnsignedCharArray> colours;
    colours->SetName("colours");
    colours->SetNumberOfComponents(3);
    colours->SetNumberOfTuples(n);
    const VertexColors& vc = face.vertexColors();
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) {
            const float c = vc.rows() == n ? vc(i, k) : 0.8f;
            colours->SetValue(i * 3 + k, static_cast<unsigned char>(
                                             std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f)));
        }

    d.normals = vtkSmartPointer<vtkFloatArray>::New();
    d.normals->SetName("normals");
    d.normals->SetNumberOfComponents(3);
    d.normals->SetNumberOfTuples(n);

    d.poly = vtkSmartPointer<vtkPolyData>::New();
    d.poly->SetPoints(pts);
    d.poly->SetPolys(cells);
    d.poly->GetPointData()->SetScalars(colours);
    d.poly->GetPointData()->SetNormals(d.normals);

    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(d.poly);
    mapper->SetScalarModeToUsePointData();
    mapper->SetColorModeToDirectScalars();
    mapper->ScalarVisibilityOn();

    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    vtkProperty* prop = actor->GetProperty();
    prop->SetInterpolationToGouraud();
    prop->SetAmbient(0.18);
    prop->SetDiffuse(0.82);
    prop->SetSpecular(0.10);
    prop->SetSpecularPower(18.0);
    prop->SetSpecularColor(1.0, 0.95, 0.9);
    prop->BackfaceCullingOn();  // as in the studio's 3D view: same image, far cheaper on llvmpipe

    d.renderer = vtkSmartPointer<vtkRenderer>::New();
    d.renderer->AddActor(actor);
    d.renderer->SetBackground(settings.background.x(), settings.background.y(),
                              settings.background.z());
    d.renderer->AutomaticLightCreationOff();
    d.renderer->TwoSidedLightingOn();

    // Fixed camera framing the neutral head from the front: the top of the head down to a
    // little below the chin (1.6 head widths), with a margin.
    const Vertices& v0 = face.neutral();
    const Eigen::RowVector3f lo = v0.colwise().minCoeff(), hi = v0.colwise().maxCoeff();
    const float width = hi.x() - lo.x();
    const float top = hi.y();
    const float bottom = std::max(lo.y(), top - 1.6f * width);
    const float frameH = (top - bottom) * 1.10f;
    const float aspect = float(settings.width) / float(settings.height);
    const float viewH = std::max(frameH, (width * 1.15f) / aspect);
    const float viewAngle = 25.0f;
    const float dist = 0.5f * viewH / std::tan(0.5f * viewAngle * 3.14159265f / 180.0f);
    const Eigen::Vector3f focal(0.5f * (lo.x() + hi.x()), 0.5f * (top + bottom),
                                0.5f * (lo.z() + hi.z()));
    vtkCamera* cam = d.renderer->GetActiveCamera();
    cam->SetFocalPoint(focal.x(), focal.y(), focal.z());
    cam->SetPosition(focal.x(), focal.y(), hi.z() + dist);
    cam->SetViewUp(0, 1, 0);
    cam->SetViewAngle(viewAngle);
    cam->SetClippingRange(0.5 * dist, hi.z() - lo.z() + 2.0 * dist);

    // Three-point lighting: warm key from the upper right of the camera, cool fill from the
    // left, a rim light from behind.
    addLight(d.renderer, focal, Eigen::Vector3f(-0.55f, 0.55f, 1.0f), 0.85, {1.0f, 0.97f, 0.92f});
    addLight(d.renderer, focal, Eigen::Vector3f(0.8f, 0.05f, 0.9f), 0.38, {0.88f, 0.92f, 1.0f});
    addLight(d.renderer, focal, Eigen::Vector3f(0.2f, 0.8f, -1.0f), 0.35, {1.0f, 1.0f, 1.0f});

    d.window = vtkSmartPointer<vtkRenderWindow>::New();
    d.window->SetDisplayId(d.display);
    d.window->SetOffScreenRendering(1);
    d.window->SetMultiSamples(0);
    d.window->SetSize(settings.width, settings.height);
    d.window->AddRenderer(d.renderer);
    d.pixels = vtkSmartPointer<vtkUnsignedCharArray>::New();
    return r;
}

const RenderSettings& FaceRenderer::settings() const {
    return m_impl->settings;
}

Result<RgbaImage> FaceRenderer::render(const Vertices& vertices) {
    Impl& d = *m_impl;
    const int n = d.face->vertexCount();
    if (vertices.rows() != n)
        return makeError(ErrorCode::InvalidArgument, "render: expected " + std::to_string(n) +
                                                         " vertices, found " +
                                                         std::to_string(vertices.rows()));
    std::memcpy(d.points->GetPointer(0), vertices.data(), sizeof(float) * size_t(n) * 3);
    d.points->Modified();
    const Vertices normals = vertexNormals(vertices, d.face->triangles());
    std::memcpy(d.normals->GetPointer(0), normals.data(), sizeof(float) * size_t(n) * 3);
    d.normals->Modified();
    // (no d.poly->Modified(): the arrays' times propagate and keep the index buffer)

    const int w = d.settings.width, h = d.settings.height;
    {
        std::lock_guard<std::mutex> lock(vtkRenderMutex());
        d.window->Render();
        if (d.window->GetRGBACharPixelData(0, 0, w - 1, h - 1, 0, d.pixels) == VTK_ERROR)
            return makeError(ErrorCode::Internal, "render: reading the frame buffer failed");
    }
    RgbaImage image;
    image.width = w;
    image.height = h;
    image.pixels.resize(size_t(w) * size_t(h) * 4);
    const unsigned char* src = d.pixels->GetPointer(0);
    // OpenGL rows are bottom first; RgbaImage rows are top first. The frame is opaque.
    for (int y = 0; y < h; ++y) {
        const unsigned char* row = src + size_t(h - 1 - y) * size_t(w) * 4;
        uint8_t* dst = image.pixels.data() + size_t(y) * size_t(w) * 4;
        std::memcpy(dst, row, size_t(w) * 4);
        for (int x = 0; x < w; ++x)
            dst[x * 4 + 3] = 255;
    }
    return image;
}

Result<RgbaImage> FaceRenderer::renderFrame(const float* frame) {
    m_impl->face->pose(frame, m_impl->posed);
    return render(m_impl->posed);
}

}  // namespace ls
