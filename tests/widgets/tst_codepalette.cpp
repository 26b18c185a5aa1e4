#include <QTest>

#include <cmath>

#include "widgets/common/codepalette.h"

using namespace ls::widgets;

namespace {
// Euclidean distance in OKLab-ish terms: lightness difference plus a hue/chroma proxy from RGB.
double rgbDistance(const QColor& a, const QColor& b) {
    const double dr = a.redF() - b.redF(), dg = a.greenF() - b.greenF(), db = a.blueF() - b.blueF();
    return std::sqrt(dr * dr + dg * dg + db * db);
}
}  // namespace

class TestCodePalette : public QObject {
    Q_OBJECT
private Q_SLOTS:
    // The palette is a fixed function of the code id: these values are what every view shows,
    // in every run and on every machine (a change here is a visible change for users).
    void fixedColours_data() {
        QTest::addColumn<int>("code");
        QTest::addColumn<QString>("expected");
        QTest::newRow("none") << -1 << "#4a4d52";
        QTest::newRow("0") << 0 << "#b25e59";
        QTest::newRow("1") << 1 << "#4fad84";
        QTest::newRow("2") << 2 << "#c2a7f4";
        QTest::newRow("17") << 17 << "#4eccd6";
        QTest::newRow("42") << 42 << "#f49f81";
        QTest::newRow("199") << 199 << "#d47d70";
        QTest::newRow("1500 (past the cache)") << 1500 << "#f499ac";
    }
    void fixedColours() {
        QFETCH(int, code);
        QFETCH(QString, expected);
        // Same answer on every call (cached and uncached paths agree).
        for (int i = 0; i < 3; ++i)
            QCOMPARE(codeColour(code).name(), expected);
    }

    void neighbouringCodesDiffer() {
        for (int k = 0; k < 512; ++k) {
            const double d = rgbDistance(codeColour(k), codeColour(k + 1));
            QVERIFY2(d > 0.12,
                     qPrintable(
                         QStringLiteral("codes %1 and %2 too alike: %3").arg(k).arg(k + 1).arg(d)));
        }
    }

    void coloursAreValidAndReadOnTheDarkBase() {
        const QColor base(0x1f, 0x21, 0x24);
        for (int k = 0; k < 256; ++k) {
            const QColor c = codeColour(k);
            QVERIFY(c.isValid());
            const double l = perceptualLightness(c);
            QVERIFY2(l > 0.5 && l < 0.85, qPrintable(QString::number(l)));
            QVERIFY(perceptualLightness(c) - perceptualLightness(base) > 0.25);
            // The label colour contrasts with its block.
            QVERIFY(std::abs(perceptualLightness(codeTextColour(k)) - l) > 0.3);
        }
    }

    void heatColourIsMonotoneInLightness_data() {
        QTest::addColumn<double>("lo");
        QTest::addColumn<double>("hi");
        QTest::newRow("0 < 0.25") << 0.0 << 0.25;
        QTest::newRow("0.25 < 0.5") << 0.25 << 0.5;
        QTest::newRow("0.5 < 0.75") << 0.5 << 0.75;
        QTest::newRow("0.75 < 1") << 0.75 << 1.0;
    }
    void heatColourIsMonotoneInLightness() {
        QFETCH(double, lo);
        QFETCH(double, hi);
        QVERIFY(perceptualLightness(heatColour(lo)) < perceptualLightness(heatColour(hi)));
    }

    void heatColourClamps() {
        QCOMPARE(heatColour(-3).name(), heatColour(0).name());
        QCOMPARE(heatColour(7).name(), heatColour(1).name());
        QCOMPARE(heatColour(std::nan("")).name(), heatColour(0).name());
        QCOMPARE(heatColour(0).name(), QStringLiteral("#440154"));
        QCOMPARE(heatColour(1).name(), QStringLiteral("#fde725"));
    }
};

QTEST_MAIN(TestCodePalette)
#include "tst_codepalette.moc"
