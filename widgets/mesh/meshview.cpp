#include "widgets/mesh/meshview.h"

#include <mutex>

#include "core/base/renderlock.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QOpenGLWindow>
#include <QPainter>
#include <QSurfaceFormat>
#include <QVBoxLayout>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <Eigen/Geometry>

#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkIdTypeArray.h>
#include <vtkLightKit.h>
#include <vtkNew.h>
#include <vtkOpenGLFramebufferObject.h>
#include <vtkOpenGLState.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

namespace ls::widgets {

namespace {

constexpr double kViewAngle = 30.0;                // degrees, vertical
constexpr double kFrameMargin = 1.18;              // head height x this fills the view
constexpr float kSkin[3] = {0.87f, 0.71f, 0.61f};  // when the mesh has no colours
constexpr qint64 kFpsWindowMs = 2000;

// One VTK polydata + actor for a mesh of fixed topology whose points change in place.
struct MeshActor {
    vtkNew<vtkPolyData> poly;
    vtkNew<vtkFloatArray> points;
    vtkNew<vtkFloatArray> normals;
    vtkNew<vtkUnsignedCharArray> colors;
    vtkNew<vtkPolyDataMapper> mapper;
    vtkNew<vtkActor> actor;

    MeshActor() {
        points->SetNumberOfComponents(3);
        normals->SetNumberOfComponents(3);
        normals->SetName("Normals");
        colors->SetNumberOfComponents(3);
        colors->SetName("Colors");
        vtkNew<vtkPoints> pts;
        pts->SetData(points);
        poly->SetPoints(pts);
        poly->GetPointData()->SetNormals(normals);
        mapper->SetInputData(poly);
        mapper->SetScalarModeToUsePointData();
        mapper->SetColorModeToDirectScalars();
        actor->SetMapper(mapper);
        actor->VisibilityOff();
    }

    void setTopology(const Triangles& triangles, int vertexCount) {
        vtkNew<vtkIdTypeArray> offsets, connectivity;
        offsets->SetNumberOfValues(triangles.rows() + 1);
        connectivity->SetNumberOfValues(triangles.rows() * 3);
        for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
            offsets->SetValue(t, vtkIdType(3 * t));
            for (int k = 0; k < 3; ++k)
                connectivity->SetValue(3 * t + k, triangles(t, k));
        }
        offsets->SetValue(triangles.rows(), vtkIdType(3 * triangles.rows()));
        vtkNew<vtkCellArray> cells;
        cells->SetData(offsets, connectivity);
        poly->SetPolys(cells);
        points->SetNumberOfTuples(vertexCount);
        normals->SetNumberOfTuples(vertexCount);
    }

    void setColors(const VertexColors& c) {
        colors->SetNumberOfTuples(c.rows());
        unsigned char* out = colors->GetPointer(0);
        for (Eigen::Index i = 0; i < c.rows(); ++i) {
            for (int k = 0; k < 3; ++k) {
                out[3 * i + k] =
                    static_cast<unsigned char>(std::lround(std::clamp(c(i, k), 0.0f, 1.0f) * 255));
            }
        }
        poly->GetPointData()->SetScalars(colors);
        mapper->ScalarVisibilityOn();
        colors->Modified();
    }

    void setVertices(const Vertices& v, const Triangles& triangles) {
        std::memcpy(points->GetPointer(0), v.data(), sizeof(float) * size_t(v.size()));
        // Area-weighted vertex normals (the cross product's length is twice the area).
        float* n = normals->GetPointer(0);
        std::fill(n, n + v.size(), 0.0f);
        for (Eigen::Index t = 0; t < triangles.rows(); ++t) {
            const int a = triangles(t, 0), b = triangles(t, 1), c = triangles(t, 2);
            const Eigen::Vector3f ab = (v.row(b) - v.row(a)).transpose();
            const Eigen::Vector3f ac = (v.row(c) - v.row(a)).transpose();
            const Eigen::Vector3f face = ab.cross(ac);
            for (const int i : {a, b, c}) {
                n[3 * i] += face.x();
                n[3 * i + 1] += face.y();
                n[3 * i + 2] += face.z();
            }
        }
        for (Eigen::Index i = 0; i < v.rows(); ++i) {
            const float len = std::sqrt(n[3 * i] * n[3 * i] + n[3 * i + 1] * n[3 * i + 1] +
                                        n[3 * i + 2] * n[3 * i + 2]);
            if (len > 0) {
                for (int k = 0; k < 3; ++k)
                    n[3 * i + k] /= len;
            } else {
                n[3 * i + 2] = 1.0f;
            }
        }
        // The arrays' modification times propagate to the mapper; poly->Modified() would also
        // make VTK rebuild the triangle index buffer every frame (~1 ms of 19k triangles).
        points->Modified();
        normals->Modified();
    }
};

}  // namespace

struct MeshView::Vtk {
    vtkNew<vtkGenericOpenGLRenderWindow> window;
    vtkNew<vtkRenderer> renderer;
    vtkNew<vtkLightKit> lights;
    MeshActor mesh;
    MeshActor ghost;
    vtkNew<vtkCallbackCommand> contextCallback;
    QOpenGLContext* context = nullptr;
    QSurface* surface = nullptr;
    Eigen::Vector3f boundsMin{-0.1f, -0.1f, -0.1f};
    Eigen::Vector3f boundsMax{0.1f, 0.1f, 0.1f};
};

// The native GL window inside the view. It never takes keyboard focus (the studio's shortcuts
// stay with the widgets); mouse and wheel events go to the MeshView's handlers.
class MeshView::Surface final : public QOpenGLWindow {
public:
    explicit Surface(MeshView* view) : QOpenGLWindow(QOpenGLWindow::NoPartialUpdate), m_view(view) {
        setFlag(Qt::WindowDoesNotAcceptFocus);
    }

    // The view is going away: no more calls into it (the window outlives its destructor body).
    void detach() { m_view = nullptr; }

protected:
    void initializeGL() override {
        if (m_view)
            m_view->initializeSurface();
    }
    void resizeGL(int w, int h) override {
        if (m_view)
            m_view->resizeSurface(w, h);
    }
    void paintGL() override {
        if (m_view)
            m_view->paintSurface();
    }
    bool event(QEvent* event) override {
        if (m_view && m_view->forwardInput(event))
            return true;
        return QOpenGLWindow::event(event);
    }

private:
    MeshView* m_view;
};

MeshView::MeshView(QWidget* parent) : QWidget(parent), m_vtk(std::make_unique<Vtk>()) {
    // The context VTK needs: desktop OpenGL 3.2 core, no MSAA (STACK.md pitfall 8).
    QSurfaceFormat format = QSurfaceFormat::defaultFormat();
    format.setRenderableType(QSurfaceFormat::OpenGL);
    format.setVersion(3, 2);
    format.setProfile(QSurfaceFormat::CoreProfile);
    format.setDepthBufferSize(24);
    format.setStencilBufferSize(0);
    format.setSamples(0);
    format.setSwapInterval(0);
    m_surface = new Surface(this);
    m_surface->setFormat(format);
    m_container = QWidget::createWindowContainer(m_surface, this);
    m_container->setFocusPolicy(Qt::NoFocus);
    m_container->setMinimumSize(1, 1);
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(m_container);
    setFocusPolicy(Qt::StrongFocus);
    setMouseTracking(false);
    m_clock.start();

    Vtk& v = *m_vtk;
    v.window->SetMultiSamples(0);
    v.window->SetFrameBlitModeToNoBlit();  // paintGL blits into Qt's framebuffer itself
    v.window->AddRenderer(v.renderer);
    v.renderer->GradientBackgroundOn();
    v.renderer->SetBackground(0.25, 0.25, 0.27);   // bottom
    v.renderer->SetBackground2(0.37, 0.37, 0.39);  // top
    v.renderer->AutomaticLightCreationOff();
    v.renderer->SetUseDepthPeeling(false);
    // Three-point light: a warm key from above left, a cool fill, a back (rim) light.
    v.lights->SetKeyLightIntensity(0.85);
    v.lights->SetKeyLightWarmth(0.58);
    v.lights->SetKeyLightElevation(45);
    v.lights->SetKeyLightAzimuth(-20);
    v.lights->SetKeyToFillRatio(2.8);
    v.lights->SetFillLightWarmth(0.45);
    v.lights->SetKeyToBackRatio(3.0);
    v.lights->SetKeyToHeadRatio(4.0);
    v.lights->AddLightsToRenderer(v.renderer);
    for (MeshActor* m : {&v.mesh, &v.ghost}) {
        vtkProperty* p = m->actor->GetProperty();
        p->SetInterpolationToPhong();
        p->SetAmbient(0.10);
        p->SetDiffuse(0.90);
        p->SetSpecular(0.12);
        p->SetSpecularPower(18.0);
        p->SetSpecularColor(1.0, 0.96, 0.92);
        // Back faces never show on the closed head (only inside the open neck from below), and
        // culling them is the cheapest speed-up under software GL: 800x600 36 -> 52 fps.
        p->BackfaceCullingOn();
        v.renderer->AddActor(m->actor);
    }
    v.ghost.mapper->ScalarVisibilityOff();
    v.ghost.actor->GetProperty()->SetColor(0.62, 0.76, 0.95);
    v.ghost.actor->GetProperty()->SetOpacity(0.55);
    v.renderer->GetActiveCamera()->SetViewAngle(kViewAngle);

    // VTK asks for its context through these events: make Qt's context current directly
    // (the surface's own makeCurrent would do too; this skips its checks).
    v.contextCallback->SetClientData(m_vtk.get());
    v.contextCallback->SetCallback([](vtkObject*, unsigned long event, void* client, void* call) {
        auto* vtk = static_cast<Vtk*>(client);
        if (!vtk->context)
            return;
        if (event == vtkCommand::WindowMakeCurrentEvent) {
            if (QOpenGLContext::currentContext() != vtk->context)
                vtk->context->makeCurrent(vtk->surface);
        } else if (event == vtkCommand::WindowIsCurrentEvent) {
            *static_cast<bool*>(call) = QOpenGLContext::currentContext() == vtk->context;
        }
    });
    v.window->AddObserver(vtkCommand::WindowMakeCurrentEvent, v.contextCallback);
    v.window->AddObserver(vtkCommand::WindowIsCurrentEvent, v.contextCallback);
    resetView();
}

MeshView::~MeshView() {
    QObject::disconnect(m_contextConnection);
    if (m_glReady) {
        m_surface->makeCurrent();
        m_vtk->window->Finalize();
        m_vtk->window->SetReadyForRendering(false);
        m_surface->doneCurrent();
        m_glReady = false;
    }
    m_vtk->context = nullptr;
    m_vtk->window->RemoveObserver(m_vtk->contextCallback);
    m_surface->detach();
    delete m_container;  // and the surface with it, before the VTK objects go
}

void MeshView::initializeSurface() {
    std::lock_guard<std::mutex> lock(vtkRenderMutex());
    Vtk& v = *m_vtk;
    v.context = m_surface->context();
    v.surface = m_surface;
    v.window->SetOwnContext(0);
    v.window->SetReadyForRendering(true);
    v.window->SetForceMaximumHardwareLineWidth(1);
    v.window->OpenGLInitContext();
    const qreal dpr = m_surface->devicePixelRatio();
    v.window->SetSize(std::max(1, int(m_surface->width() * dpr)),
                      std::max(1, int(m_surface->height() * dpr)));
    m_glReady = true;
    QObject::disconnect(m_contextConnection);
    m_contextConnection =
        connect(m_surface->context(), &QOpenGLContext::aboutToBeDestroyed, this, [this] {
            if (!m_glReady)
                return;
            m_surface->makeCurrent();
            m_vtk->window->Finalize();
            m_surface->doneCurrent();
            m_glReady = false;
            m_vtk->context = nullptr;
        });
}

void MeshView::resizeSurface(int w, int h) {
    const qreal dpr = m_surface->devicePixelRatio();
    m_vtk->window->SetSize(std::max(1, int(w * dpr)), std::max(1, int(h * dpr)));
}

void MeshView::renderVtk() {
    Vtk& v = *m_vtk;
    vtkOpenGLState* state = v.window->GetState();
    state->vtkglDepthFunc(GL_LEQUAL);  // Qt leaves GL_LESS
    v.renderer->ResetCameraClippingRange();
    v.window->Render();
}

void MeshView::paintSurface() {
    if (!m_glReady)
        return;
    Vtk& v = *m_vtk;
    const qreal dpr = m_surface->devicePixelRatio();
    const int w = std::max(1, int(m_surface->width() * dpr));
    const int h = std::max(1, int(m_surface->height() * dpr));
    std::unique_lock<std::mutex> lock(vtkRenderMutex());  // see core/base/renderlock.h
    vtkOpenGLState* state = v.window->GetState();
    state->Reset();  // Qt changed GL state behind VTK's cache
    state->Push();
    renderVtk();

    // Blit VTK's display framebuffer into the window's.
    QOpenGLExtraFunctions* f = m_surface->context()->extraFunctions();
    f->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m_surface->defaultFramebufferObject());
    const GLenum backBuffer =
        m_surface->defaultFramebufferObject() ? GL_COLOR_ATTACHMENT0 : GL_BACK;
    f->glDrawBuffers(1, &backBuffer);
    const GLboolean scissor = f->glIsEnabled(GL_SCISSOR_TEST);
    if (scissor) {
        state->vtkglDisable(GL_SCISSOR_TEST);
        f->glDisable(GL_SCISSOR_TEST);
    }
    const int* size = v.window->GetRenderFramebuffer()->GetLastSize();
    // Same size (the usual case): a plain copy; llvmpipe filters a GL_LINEAR blit per pixel.
    const GLenum filter = size[0] == w && size[1] == h ? GL_NEAREST : GL_LINEAR;
    v.window->BlitDisplayFramebuffer(0, 0, 0, size[0], size[1], 0, 0, w, h, GL_COLOR_BUFFER_BIT,
                                     filter);
    state->Pop();
    lock.unlock();

    if (!m_overlayText.isEmpty()) {
        QPainter painter(m_surface);
        drawOverlay(painter, m_surface->size());
    }

    ++m_painted;
    const qint64 now = m_clock.elapsed();
    m_paintTimes.push_back(now);
    const auto old = std::find_if(m_paintTimes.begin(), m_paintTimes.end(),
                                  [&](qint64 t) { return now - t <= kFpsWindowMs; });
    m_paintTimes.erase(m_paintTimes.begin(), old);
}

void MeshView::drawOverlay(QPainter& painter, const QSize& size) const {
    QFont font = painter.font();
    font.setPointSizeF(std::max(8.0, font.pointSizeF()));
    painter.setFont(font);
    const QRect box = painter.fontMetrics()
                          .boundingRect(QRect(QPoint(0, 0), size), Qt::AlignLeft, m_overlayText)
                          .adjusted(-6, -3, 6, 3)
                          .translated(10, 10);
    painter.fillRect(box, QColor(0, 0, 0, 110));
    painter.setPen(QColor(235, 235, 235));
    painter.drawText(box, Qt::AlignCenter, m_overlayText);
}

QImage MeshView::grabFramebuffer() {
    if (!m_glReady || !m_surface->isExposed())
        return {};
    Vtk& v = *m_vtk;
    m_surface->makeCurrent();
    const qreal dpr = m_surface->devicePixelRatio();
    const int w = std::max(1, int(m_surface->width() * dpr));
    const int h = std::max(1, int(m_surface->height() * dpr));
    QImage image(w, h, QImage::Format_RGBX8888);
    {
        std::lock_guard<std::mutex> lock(vtkRenderMutex());
        vtkOpenGLState* state = v.window->GetState();
        state->Reset();
        state->Push();
        renderVtk();
        vtkOpenGLFramebufferObject* display = v.window->GetDisplayFramebuffer();
        display->Bind(GL_READ_FRAMEBUFFER);
        display->ActivateReadBuffer(0);
        QOpenGLExtraFunctions* f = m_surface->context()->extraFunctions();
        f->glPixelStorei(GL_PACK_ALIGNMENT, 4);
        const int* size = v.window->GetRenderFramebuffer()->GetLastSize();
        if (size[0] == w && size[1] == h) {
            f->glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, image.bits());
        } else {
            image.fill(Qt::black);
        }
        state->Pop();
    }
    m_surface->doneCurrent();
    image = image.mirrored();  // GL rows run bottom-up
    image.setDevicePixelRatio(dpr);
    if (!m_overlayText.isEmpty()) {
        QPainter painter(&image);
        drawOverlay(painter, size());
    }
    return image;
}

void MeshView::requestRender() {
    // QWindow::requestUpdate (what QOpenGLWindow::update uses) waits 5 ms on xcb before it
    // paints: a quarter of a 60 fps frame. Render on the next event-loop pass instead, once
    // however many changes arrive before it.
    if (m_renderPending)
        return;
    m_renderPending = true;
    QMetaObject::invokeMethod(
        this,
        [this]() {
            m_renderPending = false;
            if (!m_glReady || !m_surface->isExposed()) {
                m_surface->update();  // Qt paints it when the window is exposed
                return;
            }
            m_surface->makeCurrent();
            paintSurface();
            m_surface->context()->swapBuffers(m_surface);
        },
        Qt::QueuedConnection);
}

bool MeshView::forwardInput(QEvent* event) {
    switch (event->type()) {
        case QEvent::MouseButtonPress:
            setFocus(Qt::MouseFocusReason);
            mousePressEvent(static_cast<QMouseEvent*>(event));
            return true;
        case QEvent::MouseMove:
            mouseMoveEvent(static_cast<QMouseEvent*>(event));
            return true;
        case QEvent::MouseButtonRelease:
            mouseReleaseEvent(static_cast<QMouseEvent*>(event));
            return true;
        case QEvent::MouseButtonDblClick:
            mouseDoubleClickEvent(static_cast<QMouseEvent*>(event));
            return true;
        case QEvent::Wheel:
            wheelEvent(static_cast<QWheelEvent*>(event));
            return true;
        default:
            return false;
    }
}

double MeshView::measuredFps() const {
    if (m_paintTimes.size() < 2)
        return 0.0;
    const double span = double(m_paintTimes.back() - m_paintTimes.front());
    return span > 0 ? 1000.0 * double(m_paintTimes.size() - 1) / span : 0.0;
}

bool MeshView::setMesh(const Triangles& triangles, const VertexColors& colors,
                       const Vertices& neutral) {
    Vtk& v = *m_vtk;
    const Eigen::Index n = neutral.rows();
    bool valid = n > 0 && triangles.rows() > 0 && (colors.rows() == 0 || colors.rows() == n);
    if (valid && (triangles.minCoeff() < 0 || triangles.maxCoeff() >= n))
        valid = false;
    if (valid && !neutral.allFinite())
        valid = false;
    m_haveGhost = false;
    v.ghost.actor->VisibilityOff();
    if (!valid) {
        m_triangles.resize(0, 3);
        m_neutral.resize(0, 3);
        v.mesh.actor->VisibilityOff();
        requestRender();
        return n == 0 && triangles.rows() == 0;  // clearing with an empty mesh is fine
    }
    m_triangles = triangles;
    m_neutral = neutral;
    v.mesh.setTopology(triangles, int(n));
    v.ghost.setTopology(triangles, int(n));
    if (colors.rows() == n) {
        v.mesh.setColors(colors);
    } else {
        v.mesh.poly->GetPointData()->SetScalars(nullptr);
        v.mesh.mapper->ScalarVisibilityOff();
        v.mesh.actor->GetProperty()->SetColor(kSkin[0], kSkin[1], kSkin[2]);
    }
    v.mesh.setVertices(neutral, triangles);
    v.mesh.actor->VisibilityOn();
    v.boundsMin = neutral.colwise().minCoeff().transpose();
    v.boundsMax = neutral.colwise().maxCoeff().transpose();
    updateGhostPlacement();
    resetView();
    return true;
}

bool MeshView::setVertices(const Vertices& vertices) {
    if (m_neutral.rows() == 0 || vertices.rows() != m_neutral.rows())
        return false;
    m_vtk->mesh.setVertices(vertices, m_triangles);
    requestRender();
    return true;
}

int MeshView::vertexCount() const {
    return int(m_neutral.rows());
}

bool MeshView::setGhostVertices(const Vertices& vertices) {
    if (m_neutral.rows() == 0 || vertices.rows() != m_neutral.rows())
        return false;
    m_vtk->ghost.setVertices(vertices, m_triangles);
    m_haveGhost = true;
    m_vtk->ghost.actor->SetVisibility(m_ghostVisible);
    requestRender();
    return true;
}

void MeshView::setGhostVisible(bool visible) {
    m_ghostVisible = visible;
    m_vtk->ghost.actor->SetVisibility(visible && m_haveGhost);
    requestRender();
}

void MeshView::setGhostPlacement(GhostPlacement placement) {
    m_ghostPlacement = placement;
    updateGhostPlacement();
    requestRender();
}

void MeshView::updateGhostPlacement() {
    const double width = double(m_vtk->boundsMax.x() - m_vtk->boundsMin.x());
    if (m_ghostPlacement == GhostPlacement::Beside) {
        m_vtk->ghost.actor->SetPosition(1.1 * width, 0, 0);
        m_vtk->ghost.actor->GetProperty()->SetOpacity(0.7);
    } else {
        m_vtk->ghost.actor->SetPosition(0, 0, 0);
        m_vtk->ghost.actor->GetProperty()->SetOpacity(0.35);
    }
}

void MeshView::setOverlayText(const QString& text) {
    m_overlayText = text;
    requestRender();
}

void MeshView::resetView() {
    vtkCamera* camera = m_vtk->renderer->GetActiveCamera();
    camera->SetFocalPoint(0, 0, 0);
    camera->SetPosition(0, 0, 1);
    camera->SetViewUp(0, 1, 0);
    frameHead();
}

void MeshView::frameHead() {
    Vtk& v = *m_vtk;
    vtkCamera* camera = v.renderer->GetActiveCamera();
    Eigen::Vector3d lo = v.boundsMin.cast<double>(), hi = v.boundsMax.cast<double>();
    if (m_ghostVisible && m_haveGhost && m_ghostPlacement == GhostPlacement::Beside)
        hi.x() += 1.1 * (hi.x() - lo.x());
    const Eigen::Vector3d centre = 0.5 * (lo + hi);
    const Eigen::Vector3d extent = hi - lo;
    const double aspect = height() > 0 ? double(width()) / height() : 1.0;
    const double half = 0.5 * std::max(extent.y(), std::max(extent.x(), extent.z()) / aspect);
    const double distance =
        kFrameMargin * half / std::tan(0.5 * kViewAngle * M_PI / 180.0) + 0.5 * extent.z();
    double position[3], focal[3];
    camera->GetPosition(position);
    camera->GetFocalPoint(focal);
    Eigen::Vector3d direction(position[0] - focal[0], position[1] - focal[1],
                              position[2] - focal[2]);
    if (direction.norm() < 1e-9)
        direction = Eigen::Vector3d::UnitZ();
    direction.normalize();
    const Eigen::Vector3d eye = centre + distance * direction;
    camera->SetFocalPoint(centre.x(), centre.y(), centre.z());
    camera->SetPosition(eye.x(), eye.y(), eye.z());
    camera->OrthogonalizeViewUp();
    v.renderer->ResetCameraClippingRange();
    requestRender();
}

void MeshView::orbit(double azimuthDegrees, double elevationDegrees) {
    vtkCamera* camera = m_vtk->renderer->GetActiveCamera();
    camera->Azimuth(azimuthDegrees);
    camera->Elevation(std::clamp(elevationDegrees, -89.0, 89.0));
    camera->OrthogonalizeViewUp();
    m_vtk->renderer->ResetCameraClippingRange();
    requestRender();
}

void MeshView::zoom(double factor) {
    if (!(factor > 0))
        return;
    m_vtk->renderer->GetActiveCamera()->Dolly(factor);
    m_vtk->renderer->ResetCameraClippingRange();
    requestRender();
}

void MeshView::pan(double dxPixels, double dyPixels) {
    vtkCamera* camera = m_vtk->renderer->GetActiveCamera();
    double position[3], focal[3], up[3];
    camera->GetPosition(position);
    camera->GetFocalPoint(focal);
    camera->GetViewUp(up);
    const Eigen::Vector3d eye(position[0], position[1], position[2]);
    const Eigen::Vector3d at(focal[0], focal[1], focal[2]);
    const Eigen::Vector3d viewUp = Eigen::Vector3d(up[0], up[1], up[2]).normalized();
    const Eigen::Vector3d forward = (at - eye).normalized();
    const Eigen::Vector3d right = forward.cross(viewUp).normalized();
    const double worldPerPixel =
        2.0 * (at - eye).norm() * std::tan(0.5 * kViewAngle * M_PI / 180.0) / std::max(1, height());
    const Eigen::Vector3d shift = (-dxPixels * right + dyPixels * viewUp) * worldPerPixel;
    const Eigen::Vector3d newEye = eye + shift, newAt = at + shift;
    camera->SetPosition(newEye.data());
    camera->SetFocalPoint(newAt.data());
    requestRender();
}

void MeshView::mousePressEvent(QMouseEvent* event) {
    m_lastMouse = event->position().toPoint();
    m_dragButton = event->button();
    m_panDrag = event->button() == Qt::MiddleButton ||
                (event->button() == Qt::LeftButton && (event->modifiers() & Qt::ShiftModifier));
    event->accept();
}

void MeshView::mouseMoveEvent(QMouseEvent* event) {
    if (m_dragButton == Qt::NoButton)
        return;
    const QPoint p = event->position().toPoint();
    const QPoint d = p - m_lastMouse;
    m_lastMouse = p;
    if (m_panDrag) {
        pan(d.x(), d.y());
    } else if (m_dragButton == Qt::LeftButton) {
        orbit(-0.4 * d.x(), 0.4 * d.y());
    } else if (m_dragButton == Qt::RightButton) {
        zoom(std::pow(1.01, -d.y()));
    }
    event->accept();
}

void MeshView::mouseReleaseEvent(QMouseEvent* event) {
    m_dragButton = Qt::NoButton;
    m_panDrag = false;
    event->accept();
}

void MeshView::mouseDoubleClickEvent(QMouseEvent* event) {
    resetView();
    event->accept();
}

void MeshView::wheelEvent(QWheelEvent* event) {
    const double steps = event->angleDelta().y() / 120.0;
    if (steps != 0)
        zoom(std::pow(1.1, steps));
    event->accept();
}

void MeshView::keyPressEvent(QKeyEvent* event) {
    if (event->key() == Qt::Key_F && event->modifiers() == Qt::NoModifier) {
        frameHead();
        event->accept();
        return;
    }
    QWidget::keyPressEvent(event);
}

}  // namespace ls::widgets
