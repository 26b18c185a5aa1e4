// MeshView under Xvfb: the mesh shows (compared with a committed baseline PNG), setVertices
// changes the picture, resetView restores it, the ghost and overlay draw, an empty mesh is
// harmless, input on the native GL window reaches the view.
//
// Baseline tolerance: the views are compared per pixel on RGB. They match when the mean
// absolute channel difference is below 2.0 (of 255) and fewer than 0.5% of the pixels differ
// by more than 40 in any channel (software GL is deterministic on one machine; the slack
// covers a different Mesa / llvmpipe build). On a mismatch the actual image is written next
// to the test's scratch folder as <baseline>-actual.png. LS_UPDATE_BASELINES=1 rewrites the
// committed baselines instead.

#include <QDir>
#include <QGuiApplication>
#include <QImage>
#include <QKeyEvent>
#include <QOpenGLWindow>
#include <QTest>
#include <QWindow>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "tests/mesh/meshtestutil.h"
#include "widgets/mesh/meshview.h"

using ls::widgets::MeshView;

namespace {

struct Diff {
    double meanAbs = 0;      // mean |a - b| over pixels and RGB channels
    double bigFraction = 0;  // pixels with some channel differing by > 40
};

Diff compare(const QImage& a0, const QImage& b0) {
    Diff d;
    if (a0.size() != b0.size()) {
        d.meanAbs = 255;
        d.bigFraction = 1;
        return d;
    }
    const QImage a = a0.convertToFormat(QImage::Format_RGB32);
    const QImage b = b0.convertToFormat(QImage::Format_RGB32);
    double sum = 0;
    long big = 0;
    for (int y = 0; y < a.height(); ++y) {
        const QRgb* pa = reinterpret_cast<const QRgb*>(a.constScanLine(y));
        const QRgb* pb = reinterpret_cast<const QRgb*>(b.constScanLine(y));
        for (int x = 0; x < a.width(); ++x) {
            const int dr = std::abs(qRed(pa[x]) - qRed(pb[x]));
            const int dg = std::abs(qGreen(pa[x]) - qGreen(pb[x]));
            const int db = std::abs(qBlue(pa[x]) - qBlue(pb[x]));
            sum += dr + dg + db;
            if (std::max({dr, dg, db}) > 40)
                ++big;
        }
    }
    const double n = double(a.width()) * a.height();
    d.meanAbs = sum / (3 * n);
    d.bigFraction = double(big) / n;
    return d;
}

bool matches(const Diff& d) {
    return d.meanAbs < 2.0 && d.bigFraction < 0.005;
}

QString scratch() {
    QString dir = QString::fromLocal8Bit(qgetenv("LS_TEST_TMP"));
    if (dir.isEmpty())
        dir = QDir::tempPath();
    dir += "/meshview";
    std::filesystem::create_directories(dir.toStdString());
    return dir;
}

// How much of the picture is not backdrop: pixels whose colour differs from the corner's.
double foregroundFraction(const QImage& image0) {
    const QImage image = image0.convertToFormat(QImage::Format_RGB32);
    long count = 0;
    for (int y = 0; y < image.height(); ++y) {
        // The backdrop is a vertical gradient: compare with the left edge of the same row.
        const QRgb edge = image.pixel(0, y);
        for (int x = 0; x < image.width(); ++x) {
            const QRgb p = image.pixel(x, y);
            if (std::abs(qRed(p) - qRed(edge)) + std::abs(qGreen(p) - qGreen(edge)) +
                    std::abs(qBlue(p) - qBlue(edge)) >
                24)
                ++count;
        }
    }
    return double(count) / (double(image.width()) * image.height());
}

}  // namespace

class TestMeshView : public QObject {
    Q_OBJECT
private:
    std::unique_ptr<MeshView> makeView() {
        auto view = std::make_unique<MeshView>();
        view->resize(320, 240);
        view->show();
        if (!QTest::qWaitForWindowExposed(view.get()))
            return nullptr;
        return view;
    }

private Q_SLOTS:
    // Two baselines: the generated sphere (owned by this test, stable) and the ProxyHead
    // (rewrite it with LS_UPDATE_BASELINES=1 when the head's geometry changes on purpose).
    void showsTheMeshLikeTheBaseline_data() {
        QTest::addColumn<bool>("proxy");
        QTest::newRow("sphere") << false;
#ifdef LS_HAVE_PROXYHEAD
        QTest::newRow("proxy") << true;
#endif
    }

    void showsTheMeshLikeTheBaseline() {
        QFETCH(bool, proxy);
        auto view = makeView();
        QVERIFY(view);
        const ls::test::TestMesh mesh = proxy ? ls::test::testMesh() : ls::test::uvSphere();
        QVERIFY(view->setMesh(mesh.triangles, mesh.colors, mesh.neutral));
        QCOMPARE(view->vertexCount(), int(mesh.neutral.rows()));
        const QImage image = view->grabFramebuffer();
        QCOMPARE(image.size(), QSize(320, 240));
        // The head is there and covers a sensible part of the view.
        const double fg = foregroundFraction(image);
        QVERIFY2(fg > 0.1 && fg < 0.8, qPrintable(QString("foreground fraction %1").arg(fg)));

        const QString name = QString("meshview-%1.png").arg(QString::fromStdString(mesh.name));
        const QString baseline = QString(LS_SOURCE_DIR) + "/tests/mesh/baselines/" + name;
        if (qEnvironmentVariableIntValue("LS_UPDATE_BASELINES") == 1) {
            QVERIFY(image.save(baseline));
            QSKIP("baseline rewritten");
        }
        const QImage expected(baseline);
        QVERIFY2(!expected.isNull(),
                 qPrintable("missing baseline " + baseline + " (LS_UPDATE_BASELINES=1 writes it)"));
        const Diff d = compare(image, expected);
        if (!matches(d)) {
            const QString actual = scratch() + "/" + QString(name).replace(".png", "-actual.png");
            image.save(actual);
            QFAIL(qPrintable(QString("differs from %1: mean %2, %3% of pixels off; actual image "
                                     "written to %4")
                                 .arg(baseline)
                                 .arg(d.meanAbs)
                                 .arg(100 * d.bigFraction)
                                 .arg(actual)));
        }
    }

    void setVerticesChangesTheImageAndResetViewRestoresIt() {
        auto view = makeView();
        QVERIFY(view);
        const ls::test::TestMesh mesh = ls::test::testMesh();
        QVERIFY(view->setMesh(mesh.triangles, mesh.colors, mesh.neutral));
        const QImage neutral = view->grabFramebuffer();

        QVERIFY(view->setVertices(ls::test::posedTestMesh(mesh, 1.3)));
        const QImage posed = view->grabFramebuffer();
        QVERIFY2(compare(neutral, posed).bigFraction > 0.01, "posing did not change the image");
        // A wrong vertex count is refused and changes nothing.
        QVERIFY(!view->setVertices(ls::Vertices::Zero(7, 3)));
        QVERIFY(matches(compare(view->grabFramebuffer(), posed)));

        QVERIFY(view->setVertices(mesh.neutral));
        QVERIFY(matches(compare(view->grabFramebuffer(), neutral)));

        // Orbit and zoom with the mouse, then reset.
        QTest::mousePress(view.get(), Qt::LeftButton, {}, QPoint(160, 120));
        QTest::mouseMove(view.get(), QPoint(220, 100));
        QTest::mouseRelease(view.get(), Qt::LeftButton, {}, QPoint(220, 100));
        view->zoom(1.4);
        const QImage moved = view->grabFramebuffer();
        QVERIFY2(compare(neutral, moved).bigFraction > 0.01, "orbit/zoom did not change the view");
        view->resetView();
        QVERIFY(matches(compare(view->grabFramebuffer(), neutral)));

        // Key F re-frames after a zoom (same direction: the front view comes back).
        view->zoom(2.0);
        QTest::keyClick(view.get(), Qt::Key_F);
        QVERIFY(matches(compare(view->grabFramebuffer(), neutral)));
    }

    void ghostAndOverlayDraw() {
        auto view = makeView();
        QVERIFY(view);
        const ls::test::TestMesh mesh = ls::test::testMesh();
        QVERIFY(view->setMesh(mesh.triangles, mesh.colors, mesh.neutral));
        const QImage plain = view->grabFramebuffer();
        QVERIFY(view->setGhostVertices(ls::test::posedTestMesh(mesh, 0.7)));
        QVERIFY(matches(compare(view->grabFramebuffer(), plain)));  // hidden by default
        view->setGhostVisible(true);
        view->frameHead();
        const QImage ghost = view->grabFramebuffer();
        QVERIFY(compare(plain, ghost).bigFraction > 0.01);
        ghost.save(scratch() + "/ghost-beside.png");
        view->setGhostPlacement(MeshView::GhostPlacement::Overlay);
        view->resetView();
        view->grabFramebuffer().save(scratch() + "/ghost-overlay.png");
        view->setGhostVisible(false);
        view->resetView();
        QVERIFY(matches(compare(view->grabFramebuffer(), plain)));

        view->setOverlayText("token 42  p 0.31");
        const QImage overlay = view->grabFramebuffer();
        overlay.save(scratch() + "/overlay.png");
        const Diff d = compare(plain, overlay);
        QVERIFY(d.bigFraction > 0.001);
        // Only the top-left corner changed.
        QVERIFY(matches(compare(plain.copy(0, 60, 320, 180), overlay.copy(0, 60, 320, 180))));
    }

    // The view is a native child window (docs/rendering.md): what X delivers to that window
    // reaches the view's handlers, the view (not the window) takes keyboard focus, and repaints
    // are rendered and swapped on the next event-loop pass.
    void theNativeWindowForwardsInputAndRepaints() {
        auto view = makeView();
        QVERIFY(view);
        const ls::test::TestMesh mesh = ls::test::testMesh();
        QVERIFY(view->setMesh(mesh.triangles, mesh.colors, mesh.neutral));
        QWindow* surface = nullptr;
        for (QWindow* w : QGuiApplication::allWindows())
            if (qobject_cast<QOpenGLWindow*>(w) && w->isVisible())
                surface = w;
        QVERIFY(surface);
        QVERIFY(QTest::qWaitForWindowExposed(surface));
        QVERIFY(surface->flags() & Qt::WindowDoesNotAcceptFocus);
        const QImage before = view->grabFramebuffer();

        QTest::mousePress(surface, Qt::LeftButton, {}, QPoint(160, 120));
        QTest::mouseMove(surface, QPoint(230, 110));
        QTest::mouseRelease(surface, Qt::LeftButton, {}, QPoint(230, 110));
        QCOMPARE(view->window()->focusWidget(), view.get());  // the widget, not the GL window
        QVERIFY2(compare(before, view->grabFramebuffer()).bigFraction > 0.01,
                 "a drag on the native window did not orbit");

        const int64_t painted = view->paintedFrames();
        QVERIFY(view->setVertices(ls::test::posedTestMesh(mesh, 0.8)));
        QTRY_VERIFY(view->paintedFrames() > painted);
    }

    void emptyAndBadMeshesAreHarmless() {
        auto view = makeView();
        QVERIFY(view);
        QVERIFY(view->setMesh(ls::Triangles(0, 3), ls::VertexColors(0, 3), ls::Vertices(0, 3)));
        QVERIFY(!view->setVertices(ls::Vertices::Zero(3, 3)));
        view->resetView();
        view->frameHead();
        view->orbit(30, 10);
        QImage image = view->grabFramebuffer();
        QCOMPARE(image.size(), QSize(320, 240));
        QVERIFY(foregroundFraction(image) < 0.001);  // only the backdrop

        // A triangle pointing past the vertices is refused and clears.
        ls::Triangles bad(1, 3);
        bad << 0, 1, 5;
        QVERIFY(!view->setMesh(bad, ls::VertexColors(0, 3), ls::Vertices::Zero(3, 3)));
        QCOMPARE(view->vertexCount(), 0);
        image = view->grabFramebuffer();
        QVERIFY(foregroundFraction(image) < 0.001);

        // No colours: a uniform skin tone, still drawn.
        const ls::test::TestMesh mesh = ls::test::uvSphere(20, 24);
        QVERIFY(view->setMesh(mesh.triangles, ls::VertexColors(0, 3), mesh.neutral));
        QVERIFY(foregroundFraction(view->grabFramebuffer()) > 0.05);
        QVERIFY(view->paintedFrames() > 0);
    }
};

QTEST_MAIN(TestMeshView)
#include "tst_meshview.moc"
