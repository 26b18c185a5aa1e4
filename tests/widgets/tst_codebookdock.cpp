#include <QComboBox>
#include <QSignalSpy>
#include <QtTest>

#include "widgets/codebook/codebookdock.h"
#include "widgets/codebook/codebookgrid.h"
#include "widgets/codebook/codemapview.h"
#include "widgets/common/codepalette.h"
#include "widgettestutil.h"

using namespace ls::widgets;
using namespace ls::widgets::test;

namespace {

// Six codes: thumbnails of three frames in distinct greys, usage and one summary column.
std::vector<CodebookEntry> entries() {
    std::vector<CodebookEntry> out;
    const double encoded[6] = {0.1, 0.4, 0.0, 0.2, 0.25, 0.05};
    const double pitch[6] = {0.3, 0.1, 0.5, 0.0, 0.2, 0.4};
    const char* labels[6] = {"nod", "still", "hold", "smile", "nod + smile onset", "mouth open"};
    for (int c = 0; c < 6; ++c) {
        CodebookEntry e;
        e.code = c;
        for (int f = 0; f < 3; ++f) {
            QImage img(40, 40, QImage::Format_RGB32);
            img.fill(QColor(60 + 60 * f, 60 + 60 * f, 60 + 60 * f));
            e.frames.push_back(img);
        }
        e.label = labels[c];
        e.encodedShare = encoded[c];
        e.predictedShare = c == 2 ? 0.0 : 0.1;
        e.mapPosition = QPointF(c % 3, c / 3);
        e.values = {pitch[c]};
        out.push_back(e);
    }
    return out;
}

}  // namespace

class TestCodebookDock : public QObject {
    Q_OBJECT
private Q_SLOTS:
    void initTestCase() { applyDarkPalette(); }

    void sortsByUsageLabelAndSummaryColumns() {
        CodebookDock dock;
        dock.setSummaryColumns({"pitch range"});
        dock.setEntries(entries());
        QCOMPARE(dock.displayOrder(), (std::vector<int>{0, 1, 2, 3, 4, 5}));
        dock.sortBy(CodebookDock::ByEncodedUsage, Qt::DescendingOrder);
        QCOMPARE(dock.displayOrder(), (std::vector<int>{1, 4, 3, 0, 5, 2}));
        dock.sortBy(CodebookDock::FirstSummaryColumn, Qt::AscendingOrder);
        QCOMPARE(dock.displayOrder(), (std::vector<int>{3, 1, 4, 0, 5, 2}));
        dock.sortBy(CodebookDock::ByLabel, Qt::AscendingOrder);
        QCOMPARE(dock.displayOrder().front(), 2);  // "hold"
        // Predicted usage: ties (0.1) keep code order.
        dock.sortBy(CodebookDock::ByPredictedUsage, Qt::DescendingOrder);
        QCOMPARE(dock.displayOrder(), (std::vector<int>{0, 1, 3, 4, 5, 2}));
        // The combo box lists the fixed keys and the summary column, and sorts when picked.
        QCOMPARE(dock.sortBox()->count(), 5);
        QCOMPARE(dock.sortBox()->itemText(4), QString("pitch range"));
        dock.sortBox()->setCurrentIndex(CodebookDock::ByEncodedUsage);
        Q_EMIT dock.sortBox()->activated(CodebookDock::ByEncodedUsage);
        QCOMPARE(dock.sortKey(), int(CodebookDock::ByEncodedUsage));
    }

    void clickPreviewsAndDragCarriesTheCode() {
        CodebookDock dock;
        dock.setEntries(entries());
        dock.resize(900, 500);
        dock.show();
        QVERIFY(QTest::qWaitForWindowExposed(&dock));
        CodebookGrid* grid = dock.grid();
        QSignalSpy preview(&dock, &CodebookDock::codePreviewRequested);
        const QRect cell = grid->cellRect(3);
        QVERIFY(cell.isValid());
        QCOMPARE(grid->codeAt(cell.center()), 3);
        click(grid, cell.center());
        QCOMPARE(preview.count(), 1);
        QCOMPARE(preview.at(0).at(0).toInt(), 3);
        QCOMPARE(dock.selectedCode(), 3);
        QCOMPARE(grid->selectedCode(), 3);
        // Clicking a dot on the map does the same.
        CodeMapView* map = dock.map();
        click(map, map->dotPosition(5));
        QCOMPARE(preview.count(), 2);
        QCOMPARE(preview.at(1).at(0).toInt(), 5);
        QCOMPARE(dock.selectedCode(), 5);
        // The drag payload.
        std::unique_ptr<QMimeData> mime(CodebookGrid::mimeDataForCode(17));
        QVERIFY(mime->hasFormat(kCodeMimeType));
        QCOMPARE(mime->data(kCodeMimeType), QByteArray("17"));
        QCOMPARE(QString(kCodeMimeType), QString("application/x-listener-code"));
    }

    void hoverAnimatesTheThumbnail() {
        CodebookDock dock;
        dock.setEntries(entries());
        dock.resize(900, 500);
        dock.show();
        QVERIFY(QTest::qWaitForWindowExposed(&dock));
        CodebookGrid* grid = dock.grid();
        const QRect cell = grid->cellRect(1);
        QCOMPARE(grid->shownFrame(1), 0);
        sendMouse(grid, QEvent::MouseMove, cell.center(), Qt::NoButton, Qt::NoButton);
        QCOMPARE(grid->hoveredCode(), 1);
        QTRY_VERIFY_WITH_TIMEOUT(grid->shownFrame(1) != 0, 2000);
        // The cell's picture shows the current frame's grey (60 + 60 f).
        for (int attempt = 0; attempt < 5; ++attempt) {
            const int before = grid->shownFrame(1);
            const QImage shot = grid->grab().toImage();
            if (grid->shownFrame(1) != before)
                continue;
            const QColor at = shot.pixelColor(cell.center() + QPoint(0, 6));
            QVERIFY2(std::abs(at.red() - (60 + 60 * before)) <= 12,
                     qPrintable(QString("%1 at frame %2").arg(at.red()).arg(before)));
            break;
        }
        QEvent leave(QEvent::Leave);
        QApplication::sendEvent(grid, &leave);
        QCOMPARE(grid->hoveredCode(), -1);
        QCOMPARE(grid->shownFrame(1), 0);
    }

    void paintsCodeColoursAndDimsDeadCodes() {
        CodebookDock dock;
        dock.setEntries(entries());
        dock.resize(900, 500);
        dock.show();
        QVERIFY(QTest::qWaitForWindowExposed(&dock));
        CodebookGrid* grid = dock.grid();
        const QImage shot = grid->grab().toImage();
        const QRect live = grid->cellRect(0), dead = grid->cellRect(2);
        QVERIFY(near(shot.pixelColor(live.topRight() + QPoint(-3, 3)), codeColour(0)));
        // The picture of the dead code (no usage at all) is darker than a live one's.
        const QPoint inside(live.width() / 2, live.height() / 2 + 4);
        QVERIFY(shot.pixelColor(dead.topLeft() + inside).lightness() <
                shot.pixelColor(live.topLeft() + inside).lightness());
        // Details follow the selection.
        dock.setSelectedCode(4);
        dock.setOccurrences(7);
        QCOMPARE(dock.selectedCode(), 4);
    }
};

QTEST_MAIN(TestCodebookDock)
#include "tst_codebookdock.moc"
