#include <QDropEvent>
#include <QMenu>
#include <QMimeData>
#include <QSignalSpy>
#include <QTest>

#include "widgets/codebook/codebookentry.h"
#include "widgets/common/codepalette.h"
#include "widgets/common/timeaxis.h"
#include "widgets/timeline/tokentimeline.h"
#include "widgettestutil.h"

using namespace ls::widgets;
using namespace ls::widgets::test;

namespace {

// 20 windows (160 frames) over 800 px: 40 px per window, 5 px per frame.
struct Fixture {
    TimeAxis axis;
    TokenTimeline row{&axis};
    Fixture() {
        axis.setFrameCount(160);
        std::vector<ls::TokenEntry> tokens(20);
        ls::widgets::WindowAlternatives alts(20);
        for (int k = 0; k < 20; ++k) {
            tokens[size_t(k)].code = (k * 37) % 200;
            tokens[size_t(k)].probability = 0.25f + 0.03f * k;
            alts[size_t(k)] = {{tokens[size_t(k)].code, tokens[size_t(k)].probability},
                               {(k * 37 + 1) % 200, 0.2f},
                               {(k * 37 + 2) % 200, 0.1f}};
        }
        tokens[3].pinned = true;
        tokens[3].origin = ls::TokenOrigin::Manual;
        row.setTokens(tokens);
        row.setAlternatives(alts);
        row.resize(800, 46);
    }
    QPointF centreOf(int window) const { return QPointF(window * 40 + 20, 23); }
};

QList<int> lastList(const QSignalSpy& spy) {
    return spy.last().at(0).value<QList<int>>();
}

QAction* findAction(QMenu* menu, const QString& prefix) {
    for (QAction* a : menu->actions()) {
        if (a->text().startsWith(prefix))
            return a;
        if (a->menu())
            if (QAction* inner = findAction(a->menu(), prefix))
                return inner;
    }
    return nullptr;
}

}  // namespace

class TestTokenTimeline : public QObject {
    Q_OBJECT
private Q_SLOTS:
    void initTestCase() { applyDarkPalette(); }

    void windowUnderPixel_data() {
        QTest::addColumn<double>("start");
        QTest::addColumn<double>("span");
        QTest::addColumn<int>("x");
        QTest::addColumn<int>("window");
        QTest::newRow("whole, first") << 0.0 << 160.0 << 0 << 0;
        QTest::newRow("whole, 39 px") << 0.0 << 160.0 << 39 << 0;
        QTest::newRow("whole, 40 px") << 0.0 << 160.0 << 40 << 1;
        QTest::newRow("whole, last") << 0.0 << 160.0 << 799 << 19;
        QTest::newRow("zoom 5") << 64.0 << 32.0 << 500 << 10;  // 25 px per frame
        QTest::newRow("zoom 10") << 80.0 << 16.0 << 799 << 11;
    }
    void windowUnderPixel() {
        QFETCH(double, start);
        QFETCH(double, span);
        QFETCH(int, x);
        QFETCH(int, window);
        Fixture f;
        f.axis.setVisibleRange(start, span);
        QCOMPARE(f.row.windowAtX(x), window);
        const QRectF r = f.row.windowRect(window);
        QVERIFY(r.left() <= x && x < r.right());
    }

    void clickSelectsShiftClickExtendsCtrlClickToggles() {
        Fixture f;
        QSignalSpy selected(&f.row, &TokenTimeline::windowsSelected);
        click(&f.row, f.centreOf(4));
        QCOMPARE(selected.count(), 1);
        QCOMPARE(lastList(selected), (QList<int>{4}));
        QCOMPARE(f.axis.selectedWindows(), (QList<int>{4}));
        click(&f.row, f.centreOf(7), Qt::ShiftModifier);
        QCOMPARE(lastList(selected), (QList<int>{4, 5, 6, 7}));
        click(&f.row, f.centreOf(2), Qt::ShiftModifier);  // from the same anchor, leftwards
        QCOMPARE(lastList(selected), (QList<int>{2, 3, 4}));
        click(&f.row, f.centreOf(9), Qt::ControlModifier);
        QCOMPARE(lastList(selected), (QList<int>{2, 3, 4, 9}));
        click(&f.row, f.centreOf(3), Qt::ControlModifier);
        QCOMPARE(lastList(selected), (QList<int>{2, 4, 9}));
        click(&f.row, f.centreOf(9));  // a plain click starts over
        QCOMPARE(lastList(selected), (QList<int>{9}));
        const int before = selected.count();
        click(&f.row, f.centreOf(9));  // unchanged: no signal
        QCOMPARE(selected.count(), before);
    }

    void clickPastTheLastWindowClears() {
        Fixture f;
        f.axis.setFrameCount(200);  // axis longer than the tokens
        f.row.resize(1000, 46);     // still 5 px per frame
        click(&f.row, f.centreOf(2));
        QSignalSpy selected(&f.row, &TokenTimeline::windowsSelected);
        click(&f.row, QPointF(950, 20));
        QCOMPARE(selected.count(), 1);
        QVERIFY(f.axis.selectedWindows().isEmpty());
    }

    void dragSelectsTheRangeDraggedOver() {
        Fixture f;
        QSignalSpy selected(&f.row, &TokenTimeline::windowsSelected);
        press(&f.row, f.centreOf(5));
        moveHeld(&f.row, f.centreOf(6));
        moveHeld(&f.row, f.centreOf(8));
        release(&f.row, f.centreOf(8));
        QCOMPARE(f.axis.selectedWindows(), (QList<int>{5, 6, 7, 8}));
        QCOMPARE(selected.count(), 3);
        moveHeld(&f.row, QPointF(-30, 20));  // button up: no more selection
        QCOMPARE(f.axis.selectedWindows(), (QList<int>{5, 6, 7, 8}));
        press(&f.row, f.centreOf(5));
        moveHeld(&f.row, QPointF(-30, 20));  // dragged off the left edge: to window 0
        QCOMPARE(f.axis.selectedWindows(), (QList<int>{0, 1, 2, 3, 4, 5}));
    }

    void keysEmitTheirIntents() {
        Fixture f;
        QSignalSpy resample(&f.row, &TokenTimeline::resampleRequested);
        QSignalSpy pin(&f.row, &TokenTimeline::pinToggled);
        QSignalSpy takes(&f.row, &TokenTimeline::takesRequested);
        QSignalSpy all(&f.row, &TokenTimeline::resampleAllRequested);
        QTest::keyClick(&f.row, Qt::Key_R);  // nothing selected: nothing to resample
        QCOMPARE(resample.count(), 0);
        f.axis.setSelectedWindows({2, 3});
        QTest::keyClick(&f.row, Qt::Key_R);
        QCOMPARE(resample.count(), 1);
        QCOMPARE(lastList(resample), (QList<int>{2, 3}));
        QTest::keyClick(&f.row, Qt::Key_P);  // 2 unpinned, 3 pinned: pin both
        QCOMPARE(pin.count(), 1);
        QCOMPARE(lastList(pin), (QList<int>{2, 3}));
        QCOMPARE(pin.last().at(1).toBool(), true);
        f.axis.setSelectedWindows({3});
        QTest::keyClick(&f.row, Qt::Key_P);  // only pinned ones: unpin
        QCOMPARE(pin.last().at(1).toBool(), false);
        QTest::keyClick(&f.row, Qt::Key_T);
        QCOMPARE(takes.count(), 1);
        QCOMPARE(takes.last().at(0).toInt(), 3);
        QTest::keyClick(&f.row, Qt::Key_R, Qt::ControlModifier);
        QCOMPARE(all.count(), 1);
        QCOMPARE(resample.count(), 1);  // Ctrl+R is not R
    }

    void contextMenuActsOnTheSelection() {
        Fixture f;
        f.axis.setSelectedWindows({6, 7});
        QSignalSpy resample(&f.row, &TokenTimeline::resampleRequested);
        QSignalSpy pin(&f.row, &TokenTimeline::pinToggled);
        QSignalSpy takes(&f.row, &TokenTimeline::takesRequested);
        QSignalSpy setToken(&f.row, &TokenTimeline::setTokenRequested);
        std::unique_ptr<QMenu> menu(f.row.createContextMenu(7));
        QAction* r = findAction(menu.get(), "Resample");
        QVERIFY(r);
        QCOMPARE(r->shortcut(), QKeySequence(Qt::Key_R));
        r->trigger();
        QCOMPARE(lastList(resample), (QList<int>{6, 7}));
        findAction(menu.get(), "Pin")->trigger();
        QCOMPARE(lastList(pin), (QList<int>{6, 7}));
        findAction(menu.get(), "Takes")->trigger();
        QCOMPARE(takes.last().at(0).toInt(), 6);
        // "Set token" lists the alternatives of the window right-clicked, the chosen one checked.
        const int alt = (7 * 37 + 1) % 200;
        QAction* a = findAction(menu.get(), QString::number(alt) + "  (p = 0.20)");
        QVERIFY(a);
        QVERIFY(!a->isChecked());
        QVERIFY(findAction(menu.get(), QString::number(7 * 37 % 200) + "  (p")->isChecked());
        a->trigger();
        QCOMPARE(setToken.count(), 1);
        QCOMPARE(setToken.last().at(0).toInt(), 7);
        QCOMPARE(setToken.last().at(1).toInt(), alt);
    }

    void pinnedSelectionOffersUnpin() {
        Fixture f;
        f.axis.setSelectedWindows({3});
        std::unique_ptr<QMenu> menu(f.row.createContextMenu(3));
        QVERIFY(findAction(menu.get(), "Unpin"));
    }

    void rightClickOutsideTheSelectionSelectsThatWindow() {
        Fixture f;
        f.axis.setSelectedWindows({1, 2});
        press(&f.row, f.centreOf(10), Qt::NoModifier, Qt::RightButton);
        release(&f.row, f.centreOf(10), Qt::RightButton);
        QCOMPARE(f.axis.selectedWindows(), (QList<int>{10}));
        press(&f.row, f.centreOf(10), Qt::NoModifier, Qt::RightButton);
        QCOMPARE(f.axis.selectedWindows(), (QList<int>{10}));
    }

    void doubleClickSeeksToTheWindowStart() {
        Fixture f;
        QSignalSpy seek(&f.row, &TokenTimeline::seekRequested);
        QTest::mouseDClick(&f.row, Qt::LeftButton, Qt::NoModifier, f.centreOf(5).toPoint());
        QCOMPARE(seek.count(), 1);
        QCOMPARE(seek.last().at(0).toInt(), 40);
    }

    void toolTipShowsIdProbabilityAndAlternatives() {
        Fixture f;
        const QString tip = f.row.toolTipText(3);
        QVERIFY2(tip.contains("window 3"), qPrintable(tip));
        QVERIFY(tip.contains("code <b>111</b>"));  // 3 * 37
        QVERIFY(tip.contains("p = 0.34"));
        QVERIFY(tip.contains("pinned"));
        QVERIFY(tip.contains("set by hand"));
        QVERIFY(tip.contains("alternatives"));
        QVERIFY(tip.contains("112"));
        QVERIFY(tip.contains("0.20"));
        QVERIFY(tip.contains("frames 24&ndash;31"));
        QVERIFY(f.row.toolTipText(25).isEmpty());
        QVERIFY(f.row.toolTipText(-1).isEmpty());
    }

    void rendersCodeColoursPinsSelectionAndProbability() {
        Fixture f;
        f.axis.setSelectedWindows({8});
        f.axis.setPlayheadFrame(100);  // x = 500, inside window 12
        const QImage img = f.row.grab().toImage();
        // Window 5's block, away from text and bar: its code colour.
        QVERIFY2(near(img.pixelColor(5 * 40 + 4, 8), codeColour(5 * 37 % 200), 3),
                 qPrintable(img.pixelColor(5 * 40 + 4, 8).name()));
        // Pinned window 3: the light locked outline at its left edge, the block colour inside.
        const QColor outline(0xf4, 0xf4, 0xf5);
        QVERIFY2(near(img.pixelColor(3 * 40 + 1, 20), outline, 12),
                 qPrintable(img.pixelColor(3 * 40 + 1, 20).name()));
        QVERIFY(!near(img.pixelColor(2 * 40 + 1, 20), outline, 40));  // unpinned neighbour
        // ...and the pin glyph near its top-right corner: light pixels there.
        int light = 0;
        for (int y = 2; y < 16; ++y)
            for (int x = 3 * 40 + 24; x < 3 * 40 + 38; ++x)
                light += near(img.pixelColor(x, y), outline, 30) ? 1 : 0;
        QVERIFY2(light >= 6, qPrintable(QString::number(light)));
        // Selected window 8: accent outline.
        QVERIFY(near(img.pixelColor(8 * 40 + 1, 20), kAccent, 4));
        // The playhead crosses the row.
        QVERIFY(near(img.pixelColor(500, 5), kAccent, 4));
        QVERIFY(near(img.pixelColor(500, 40), kAccent, 4));
        // Probability bar: window 10 has p = 0.55 -> light from its left to about 55 %.
        const int barY = 46 - 2 - 3;
        QVERIFY(near(img.pixelColor(10 * 40 + 4, barY), outline, 30));
        QVERIFY(!near(img.pixelColor(10 * 40 + 34, barY), outline, 60));
    }

    // Dropping a code dragged from the Codebook dock on window k asks to set that token; drops
    // of other data, of an out-of-range code or past the last window are refused.
    void droppingACodeRequestsSetToken_data() {
        QTest::addColumn<QByteArray>("format");
        QTest::addColumn<QByteArray>("payload");
        QTest::addColumn<int>("window");
        QTest::addColumn<int>("expected");  // code, or -1: no request
        QTest::newRow("code on window 6")
            << QByteArray(kCodeMimeType) << QByteArray("17") << 6 << 17;
        QTest::newRow("pinned window 3") << QByteArray(kCodeMimeType) << QByteArray("0") << 3 << 0;
        QTest::newRow("plain text") << QByteArray("text/plain") << QByteArray("17") << 6 << -1;
        QTest::newRow("out of range") << QByteArray(kCodeMimeType) << QByteArray("999") << 6 << -1;
        QTest::newRow("not a number") << QByteArray(kCodeMimeType) << QByteArray("x") << 6 << -1;
    }
    void droppingACodeRequestsSetToken() {
        QFETCH(QByteArray, format);
        QFETCH(QByteArray, payload);
        QFETCH(int, window);
        QFETCH(int, expected);
        Fixture f;
        QSignalSpy spy(&f.row, &TokenTimeline::setTokenRequested);
        QMimeData mime;
        mime.setData(QString::fromLatin1(format), payload);
        QDragEnterEvent enter(f.centreOf(window).toPoint(), Qt::CopyAction, &mime, Qt::LeftButton,
                              Qt::NoModifier);
        QApplication::sendEvent(&f.row, &enter);
        QCOMPARE(enter.isAccepted(), expected >= 0);
        QDropEvent drop(f.centreOf(window), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
        QApplication::sendEvent(&f.row, &drop);
        if (expected < 0) {
            QCOMPARE(spy.count(), 0);
            return;
        }
        QCOMPARE(spy.count(), 1);
        QCOMPARE(spy.last().at(0).toInt(), window);
        QCOMPARE(spy.last().at(1).toInt(), expected);
    }

    void highlightedCodeMarksItsWindows() {
        Fixture f;
        const QColor light(0xf4, 0xf4, 0xf5);
        f.row.setHighlightedCode(5 * 37 % 200);  // window 5's code
        QCOMPARE(f.row.highlightedCode(), 5 * 37 % 200);
        const QImage img = f.row.grab().toImage();
        QVERIFY2(near(img.pixelColor(5 * 40 + 20, 3), light, 12),
                 qPrintable(img.pixelColor(5 * 40 + 20, 3).name()));
        QVERIFY(!near(img.pixelColor(6 * 40 + 20, 3), light, 40));
    }

    void setTokenRepaintsOneBlock() {
        Fixture f;
        ls::TokenEntry e;
        e.code = 42;
        e.probability = 0.9f;
        f.row.setToken(5, e);
        QCOMPARE(f.row.tokens()[5].code, 42);
        f.row.setToken(99, e);  // out of range: ignored
        QCOMPARE(int(f.row.tokens().size()), 20);
        const QImage img = f.row.grab().toImage();
        QVERIFY(near(img.pixelColor(5 * 40 + 4, 8), codeColour(42), 3));
    }
};

QTEST_MAIN(TestTokenTimeline)
#include "tst_tokentimeline.moc"
