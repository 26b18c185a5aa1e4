#include <QDoubleSpinBox>
#include <QLabel>
#include <QSignalSpy>
#include <QTest>
#include <QToolButton>

#include "widgets/transport/transportbar.h"
#include "widgettestutil.h"

using namespace ls::widgets;

class TestTransportBar : public QObject {
    Q_OBJECT
private Q_SLOTS:
    void initTestCase() { ls::widgets::test::applyDarkPalette(); }

    void formatTime_data() {
        QTest::addColumn<int>("frame");
        QTest::addColumn<double>("fps");
        QTest::addColumn<QString>("text");
        QTest::newRow("zero") << 0 << 30.0 << "00:00.00";
        QTest::newRow("one second") << 30 << 30.0 << "00:01.00";
        QTest::newRow("12.40 s") << 372 << 30.0 << "00:12.40";
        QTest::newRow("one frame") << 1 << 30.0 << "00:00.03";
        QTest::newRow("58 s") << 1740 << 30.0 << "00:58.00";
        QTest::newRow("over a minute") << 3723 << 30.0 << "02:04.10";
        QTest::newRow("25 fps") << 25 << 25.0 << "00:01.00";
        QTest::newRow("negative") << -5 << 30.0 << "00:00.00";
    }
    void formatTime() {
        QFETCH(int, frame);
        QFETCH(double, fps);
        QFETCH(QString, text);
        QCOMPARE(TransportBar::formatTime(frame, fps), text);
    }

    void buttonsEmitIntents() {
        TransportBar bar;
        QSignalSpy play(&bar, &TransportBar::playPauseRequested);
        QSignalSpy frames(&bar, &TransportBar::stepFramesRequested);
        QSignalSpy windows(&bar, &TransportBar::stepWindowsRequested);
        QSignalSpy start(&bar, &TransportBar::jumpToStartRequested);
        QSignalSpy end(&bar, &TransportBar::jumpToEndRequested);
        QSignalSpy loop(&bar, &TransportBar::loopToggled);
        auto button = [&](const char* name) {
            auto* b = bar.findChild<QToolButton*>(QString::fromLatin1(name));
            if (!b)
                qFatal("no button %s", name);
            return b;
        };
        QTest::mouseClick(button("play"), Qt::LeftButton);
        QTest::mouseClick(button("fback"), Qt::LeftButton);
        QTest::mouseClick(button("ffwd"), Qt::LeftButton);
        QTest::mouseClick(button("wback"), Qt::LeftButton);
        QTest::mouseClick(button("wfwd"), Qt::LeftButton);
        QTest::mouseClick(button("start"), Qt::LeftButton);
        QTest::mouseClick(button("end"), Qt::LeftButton);
        QTest::mouseClick(button("loop"), Qt::LeftButton);
        QCOMPARE(play.count(), 1);
        QCOMPARE(frames.count(), 2);
        QCOMPARE(frames.at(0).at(0).toInt(), -1);
        QCOMPARE(frames.at(1).at(0).toInt(), 1);
        QCOMPARE(windows.at(0).at(0).toInt(), -1);
        QCOMPARE(windows.at(1).at(0).toInt(), 1);
        QCOMPARE(start.count(), 1);
        QCOMPARE(end.count(), 1);
        QCOMPARE(loop.count(), 1);
        QCOMPARE(loop.last().at(0).toBool(), true);
        QVERIFY(bar.loopEnabled());
    }

    void spinBoxesEmitSettingsSettersDoNot() {
        TransportBar bar;
        QSignalSpy temp(&bar, &TransportBar::temperatureChanged);
        QSignalSpy topP(&bar, &TransportBar::topPChanged);
        QSignalSpy loop(&bar, &TransportBar::loopToggled);
        bar.setTemperature(1.2);
        bar.setTopP(0.5);
        bar.setLoopEnabled(true);
        QCOMPARE(temp.count(), 0);
        QCOMPARE(topP.count(), 0);
        QCOMPARE(loop.count(), 0);
        QCOMPARE(bar.temperature(), 1.2);
        QCOMPARE(bar.topP(), 0.5);
        QVERIFY(bar.loopEnabled());
        auto* t = bar.findChild<QDoubleSpinBox*>("temperature");
        t->stepUp();
        QCOMPARE(temp.count(), 1);
        QCOMPARE(temp.last().at(0).toDouble(), 1.25);
        auto* p = bar.findChild<QDoubleSpinBox*>("topP");
        p->setFocus();
        p->selectAll();
        QTest::keyClicks(p, "0.8");
        QTest::keyClick(p, Qt::Key_Return);
        QCOMPARE(topP.count(), 1);
        QCOMPARE(topP.last().at(0).toDouble(), 0.8);
        bar.setTopP(5.0);  // clamped to the range
        QCOMPARE(bar.topP(), 1.0);
    }

    void guidanceIsASettingThatAModelWithoutANullSpeakerDisables() {
        TransportBar bar;
        QSignalSpy guidance(&bar, &TransportBar::guidanceChanged);
        bar.setGuidance(2.5);
        QCOMPARE(guidance.count(), 0);
        QCOMPARE(bar.guidance(), 2.5);
        auto* g = bar.findChild<QDoubleSpinBox*>("guidance");
        QVERIFY(g);
        QVERIFY(g->isEnabled());
        g->stepUp();
        QCOMPARE(guidance.count(), 1);
        QCOMPARE(guidance.last().at(0).toDouble(), 2.75);
        bar.setGuidanceAvailable(false);
        QVERIFY(!bar.guidanceAvailable());
        QVERIFY(!g->isEnabled());
        QVERIFY(g->toolTip().contains("null speaker"));
        bar.setGuidanceAvailable(true);
        QVERIFY(g->toolTip().contains("answers"));
    }

    void showsTimeAndSeed() {
        TransportBar bar;
        bar.setFps(30);
        bar.setFrameCount(1740);
        bar.setPosition(372);
        QCOMPARE(bar.timeText(), QStringLiteral("00:12.40 / 00:58.00"));
        bar.setSeed(7);
        QCOMPARE(bar.findChild<QLabel*>("seed")->text(), QStringLiteral("seed 7"));
        QCOMPARE(bar.seed(), uint64_t(7));
        bar.setPlaying(true);
        QVERIFY(bar.isPlaying());
    }
};

QTEST_MAIN(TestTransportBar)
#include "tst_transportbar.moc"
