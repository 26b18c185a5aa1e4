#include <QTest>

#include "core/base/image.h"
#include "core/media/videoreader.h"
#include "widgets/video/videoview.h"
#include "widgettestutil.h"

using namespace ls::widgets;
using namespace ls::widgets::test;

class TestVideoView : public QObject {
    Q_OBJECT
private Q_SLOTS:
    void initTestCase() { applyDarkPalette(); }

    void letterboxKeepsTheAspect_data() {
        QTest::addColumn<QSize>("view");
        QTest::addColumn<QSize>("picture");
        QTest::addColumn<QRect>("expected");
        QTest::newRow("16:9 in 4:3") << QSize(400, 300) << QSize(160, 90) << QRect(0, 37, 400, 225);
        QTest::newRow("4:3 in 16:9") << QSize(480, 270) << QSize(64, 48) << QRect(60, 0, 360, 270);
        QTest::newRow("exact") << QSize(320, 180) << QSize(640, 360) << QRect(0, 0, 320, 180);
    }
    void letterboxKeepsTheAspect() {
        QFETCH(QSize, view);
        QFETCH(QSize, picture);
        QFETCH(QRect, expected);
        VideoView v;
        v.resize(view);
        QImage img(picture, QImage::Format_RGB32);
        img.fill(Qt::red);
        v.setImage(img);
        QCOMPARE(v.imageRect(), expected);
    }

    void showsACoreVideoFrameWithBarsAndOverlay() {
        VideoView v;
        v.resize(400, 300);
        ls::VideoFrame frame;
        frame.width = 160;
        frame.height = 90;
        frame.rgb.resize(160 * 90 * 3);
        for (size_t i = 0; i < frame.rgb.size(); i += 3) {
            frame.rgb[i] = 20;
            frame.rgb[i + 1] = 200;
            frame.rgb[i + 2] = 60;
        }
        v.setFrame(frame);
        frame.rgb.clear();  // the view keeps its own copy
        v.setFrameNumber(372);
        const QImage shot = v.grab().toImage();
        QVERIFY(near(shot.pixelColor(200, 150), QColor(20, 200, 60), 2));
        QVERIFY(near(shot.pixelColor(200, 10), QColor(0x0c, 0x0c, 0x0d), 2));   // top bar
        QVERIFY(near(shot.pixelColor(200, 290), QColor(0x0c, 0x0c, 0x0d), 2));  // bottom bar
        // The overlay box with light text sits top-left, over the bar.
        int light = 0;
        for (int y = 8; y < 30; ++y)
            for (int x = 8; x < 150; ++x)
                light += shot.pixelColor(x, y).lightness() > 160 ? 1 : 0;
        QVERIFY2(light > 20, qPrintable(QString::number(light)));
        v.setFrameNumber(-1);
        const QImage hidden = v.grab().toImage();
        light = 0;
        for (int y = 8; y < 30; ++y)
            for (int x = 8; x < 150; ++x)
                light += hidden.pixelColor(x, y).lightness() > 160 ? 1 : 0;
        QCOMPARE(light, 0);
    }

    void rgbaImageAndBadBuffers() {
        VideoView v;
        v.resize(200, 200);
        ls::RgbaImage img;
        img.width = 2;
        img.height = 2;
        img.pixels = {255, 0, 0, 255, 255, 0, 0, 255, 255, 0, 0, 255, 255, 0, 0, 255};
        v.setRgbaImage(img);
        QCOMPARE(v.image().size(), QSize(2, 2));
        QVERIFY(near(v.grab().toImage().pixelColor(100, 100), Qt::red, 2));
        img.pixels.resize(5);  // does not match 2 x 2 x 4: cleared, no crash
        v.setRgbaImage(img);
        QVERIFY(v.image().isNull());
        QVERIFY(v.imageRect().isEmpty());
        ls::VideoFrame bad;
        bad.width = 10;
        bad.height = -3;
        v.setFrame(bad);
        QVERIFY(v.image().isNull());
    }
};

QTEST_MAIN(TestVideoView)
#include "tst_videoview.moc"
