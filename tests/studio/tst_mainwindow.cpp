#include <QMenuBar>
#include <QSignalSpy>
#include <QTest>

#include <filesystem>
#include <fstream>

#include "app/studio/mainwindow.h"

using ls::studio::MainWindow;

class TestMainWindow : public QObject {
    Q_OBJECT
private Q_SLOTS:
    void hasTheMenusOfTheShell() {
        MainWindow w;
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        QStringList menus;
        for (QAction* a : w.menuBar()->actions())
            menus << a->text();
        QCOMPARE(menus, (QStringList{"&File", "&Help"}));
        QCOMPARE(w.windowTitle(), QStringLiteral("Listener Studio"));
    }

    void refusesAFileThatIsNotMediaNamingIt() {
        const QString dir = QString::fromLocal8Bit(qgetenv("LS_TEST_TMP"));
        std::filesystem::create_directories(dir.toStdString());
        const QString path = dir + "/not-media.mp4";
        std::ofstream(path.toStdString()) << "this is not a video";
        MainWindow w;
        QVERIFY(!w.openClip(path, true));
        QVERIFY2(w.lastError().contains("not-media.mp4"), qPrintable(w.lastError()));
        QCOMPARE(w.windowTitle(), QStringLiteral("Listener Studio"));
    }
};

QTEST_MAIN(TestMainWindow)
#include "tst_mainwindow.moc"
