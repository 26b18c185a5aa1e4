#pragma once

#include <QElapsedTimer>
#include <QImage>
#include <QPoint>
#include <QString>
#include <QWidget>

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "core/face/facemodel.h"  // Vertices / Triangles / VertexColors (plain Eigen types)

class QPainter;

namespace ls::widgets {

// The studio's 3D listener view: VTK rendering through vtkGenericOpenGLRenderWindow (STACK.md
// pitfall 1; docs/rendering.md) into a native child window: a QOpenGLWindow embedded with
// QWidget::createWindowContainer, not a QOpenGLWidget, so that only its own pixels are swapped
// and the rest of the window stays plain raster (why: docs/rendering.md). VTK renders into its own
// framebuffer with the window's context current and the result is blitted into the window. Needs a
// GLX context (QT_XCB_GL_INTEGRATION=xcb_glx, an X display: Xvfb in tests).
//
// Like any native child window it does not show in QWidget::grab() of an ancestor: use
// grabFramebuffer() for its pixels.
//
// Plain data in, no core/render dependency: one fixed-topology mesh (setMesh once, then
// setVertices every frame, updated in place), an optional ghost mesh of the same topology
// (a ground-truth listener) beside or over it, an overlay text. Three-point lighting, soft
// skin material with a slight specular, neutral grey backdrop.
//
// Mouse: left drag orbits, right drag or the wheel zooms, middle drag (or Shift+left) pans,
// double-click resets the view. Key F frames the head.
class MeshView final : public QWidget {
    Q_OBJECT
public:
    enum class GhostPlacement { Beside, Overlay };

    explicit MeshView(QWidget* parent = nullptr);
    ~MeshView() override;

    // Sets the topology, per-vertex colours (vertices x 3 in [0, 1]; empty: a uniform skin
    // tone) and the rest pose, and frames the head. An empty mesh clears the view (only the
    // backdrop shows). Returns false (and clears) when the shapes disagree or a triangle
    // refers to a vertex that does not exist.
    bool setMesh(const Triangles& triangles, const VertexColors& colors, const Vertices& neutral);
    // Moves the vertices (same row count as the neutral mesh; false and no change otherwise).
    // Normals are recomputed; a repaint is scheduled.
    bool setVertices(const Vertices& vertices);
    int vertexCount() const;

    // The ghost: a second copy of the mesh (same topology) with its own vertices, drawn
    // translucent pale blue, beside the main mesh (offset to the viewer's right by 1.1 head
    // widths) or over it. setGhostVertices shows it; false on a wrong row count.
    bool setGhostVertices(const Vertices& vertices);
    void setGhostVisible(bool visible);
    bool ghostVisible() const { return m_ghostVisible; }
    void setGhostPlacement(GhostPlacement placement);

    // Text in the top-left corner (e.g. "token 42  p 0.31"); empty hides it.
    void setOverlayText(const QString& text);
    QString overlayText() const { return m_overlayText; }

    // Front view of the neutral head, framed (what setMesh starts with).
    void resetView();
    // Re-centres and re-fits the head keeping the current viewing direction (key F).
    void frameHead();
    // Programmatic camera moves (the mouse handlers use them): degrees about the head's
    // vertical / horizontal axes, and a zoom factor (> 1 moves closer).
    void orbit(double azimuthDegrees, double elevationDegrees);
    void zoom(double factor);

    // Renders the current view (with its overlay text) and returns it at the view's size in
    // device pixels; a null image before the window's GL context exists (not yet shown).
    QImage grabFramebuffer();
    // Schedules a repaint of the 3D view (the setters above do it themselves).
    void requestRender();

    // Frames actually painted per second, over the last ~2 s of paints (0 before two paints),
    // and the number of paints so far. For the studio's --benchmark.
    double measuredFps() const;
    int64_t paintedFrames() const { return m_painted; }

    QSize sizeHint() const override { return {640, 540}; }
    QSize minimumSizeHint() const override { return {120, 100}; }

protected:
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void mouseDoubleClickEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void keyPressEvent(QKeyEvent* event) override;

private:
    struct Vtk;     // VTK objects, kept out of this header
    class Surface;  // the QOpenGLWindow; hands its GL callbacks and input events to this view
    void initializeSurface();
    void resizeSurface(int w, int h);
    void paintSurface();
    // Renders VTK with the surface's context current into VTK's framebuffer; the caller holds
    // the render lock and has pushed VTK's GL state.
    void renderVtk();
    void drawOverlay(QPainter& painter, const QSize& size) const;
    bool forwardInput(QEvent* event);  // the surface's mouse and wheel events
    void updateGhostPlacement();
    void pan(double dxPixels, double dyPixels);

    std::unique_ptr<Vtk> m_vtk;
    Surface* m_surface = nullptr;  // owned by m_container
    QWidget* m_container = nullptr;
    Triangles m_triangles;
    Vertices m_neutral;
    bool m_ghostVisible = false;
    bool m_haveGhost = false;
    GhostPlacement m_ghostPlacement = GhostPlacement::Beside;
    QString m_overlayText;
    bool m_glReady = false;
    bool m_renderPending = false;
    QMetaObject::Connection m_contextConnection;
    QPoint m_lastMouse;
    Qt::MouseButton m_dragButton = Qt::NoButton;
    bool m_panDrag = false;
    QElapsedTimer m_clock;
    std::vector<qint64> m_paintTimes;  // ms since m_clock started, the last paints
    int64_t m_painted = 0;
};

}  // namespace ls::widgets
