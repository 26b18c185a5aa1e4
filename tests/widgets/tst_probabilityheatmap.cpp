#include <QSignalSpy>
#include <QTest>

#include "widgets/common/codepalette.h"
#include "widgets/common/timeaxis.h"
#include "widgets/timeline/probabilityheatmap.h"
#include "widgettestutil.h"

using namespace ls::widgets;
using namespace ls::widgets::test;

namespace {
// 10 windows over 400 px (40 px each); code 5 dominates, 9 second, 2 rare.
struct Fixture {
    TimeAxis axis;
    ProbabilityHeatmap map{&axis};
    Fixture() {
        axis.setFrameCount(80);
        WindowAlternatives alts(10);
        std::vector<int> chosen(10, 5);
        for (int k = 0; k < 10; ++k)
            alts[size_t(k)] = {{5, 0.6f}, {9, 0.3f}, {k == 4 ? 2 : 9, k == 4 ? 0.1f : 0.0f}};
        alts[7] = {{9, 0.7f}, {5, 0.2f}};
        chosen[7] = 9;
        map.setData(alts, chosen);
        map.resize(400, 60);
    }
};
}  // namespace

class TestProbabilityHeatmap : public QObject {
    Q_OBJECT
private Q_SLOTS:
    void initTestCase() { applyDarkPalette(); }

    void rowsAreTheMostProbableCodes() {
        Fixture f;
        QCOMPARE(f.map.rowCodes(), (std::vector<int>{5, 9, 2}));
        f.map.setMaxRows(2);
        QCOMPARE(f.map.rowCodes(), (std::vector<int>{5, 9}));
        QCOMPARE(f.map.probability(7, 9), 0.7f);
        QCOMPARE(f.map.probability(7, 2), 0.0f);
        QCOMPARE(f.map.probability(42, 5), 0.0f);
    }

    void cellsMapToWindowAndCode_data() {
        QTest::addColumn<QPointF>("pos");
        QTest::addColumn<int>("window");
        QTest::addColumn<int>("code");
        QTest::newRow("top left") << QPointF(1, 1) << 0 << 5;
        QTest::newRow("window 7, row 2") << QPointF(290, 30) << 7 << 9;
        QTest::newRow("last row") << QPointF(399, 59) << 9 << 2;
        QTest::newRow("outside") << QPointF(-5, 10) << -1 << -1;
    }
    void cellsMapToWindowAndCode() {
        QFETCH(QPointF, pos);
        QFETCH(int, window);
        QFETCH(int, code);
        Fixture f;
        const auto cell = f.map.cellAt(pos);
        QCOMPARE(cell.first, window);
        QCOMPARE(cell.second, code);
    }

    void clickSelectsDoubleClickSetsTheCode() {
        Fixture f;
        QSignalSpy selected(&f.map, &ProbabilityHeatmap::windowsSelected);
        QSignalSpy setToken(&f.map, &ProbabilityHeatmap::setTokenRequested);
        click(&f.map, QPointF(130, 30));
        QCOMPARE(f.axis.selectedWindows(), (QList<int>{3}));
        QCOMPARE(selected.count(), 1);
        QTest::mouseDClick(&f.map, Qt::LeftButton, Qt::NoModifier, QPoint(130, 30));
        QCOMPARE(setToken.count(), 1);
        QCOMPARE(setToken.last().at(0).toInt(), 3);
        QCOMPARE(setToken.last().at(1).toInt(), 9);
    }

    void cellColourIsTheProbability() {
        Fixture f;
        const QImage img = f.map.grab().toImage();
        // Window 6, code 9 (row 1, y 20..40): p = 0.3, away from the chosen mark and labels.
        QVERIFY2(near(img.pixelColor(6 * 40 + 3, 22), heatColour(0.3), 3),
                 qPrintable(img.pixelColor(6 * 40 + 3, 22).name()));
        // Window 7, code 9 is chosen there: the white mark in the cell centre.
        QVERIFY(near(img.pixelColor(7 * 40 + 20, 30), QColor(0xf4, 0xf4, 0xf5), 3));
        // Row label: code 5's swatch at the left edge.
        QVERIFY(near(img.pixelColor(5, 10), codeColour(5), 3));
    }
};

QTEST_MAIN(TestProbabilityHeatmap)
#include "tst_probabilityheatmap.moc"
