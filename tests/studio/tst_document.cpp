// StudioDocument: edits as undo commands over the Session, worker-thread loading, projects.
#include <QFile>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>

#include <cmath>

#include "app/studio/studiodocument.h"
#include "core/audio/audiobuffer.h"
#include "core/face/proxyhead.h"
#include "core/motion/flamejson.h"
#include "tests/studio/studiotestutil.h"

using namespace ls;
using namespace ls::studio;

namespace {

ClipSources writeClip(const QString& dir, double seconds) {
    return test::writeTestClip(dir, seconds, QStringLiteral("speech.wav"));
}

const QString kModel = QStringLiteral(LS_SOURCE_DIR "/models/studio.lsm");

std::vector<int> codes(const StudioDocument& d) {
    std::vector<int> out;
    for (const auto& e : d.session()->tokens())
        out.push_back(e.code);
    return out;
}

}  // namespace

class TestDocument : public QObject {
    Q_OBJECT
private Q_SLOTS:
    void opensOnAWorkerThread();
    void editsUndoAndRedoExactly();
    void editsAreRefusedWhileBusy();
    void badClipKeepsThePreviousSession();
    void projectSaveAndReopenAndRecovery();
    void aLongClipIsShownFirstAndGeneratesTheRestInTheBackground();
};

void TestDocument::opensOnAWorkerThread() {
    QTemporaryDir dir;
    StudioDocument doc;
    QSignalSpy busy(&doc, &StudioDocument::busyChanged);
    QSignalSpy replaced(&doc, &StudioDocument::sessionReplaced);
    QSignalSpy progress(&doc, &StudioDocument::progressChanged);
    bool done = false;
    doc.open(writeClip(dir.path(), 6.0), kModel, 7, [&](const Status& s) {
        QVERIFY2(s.ok(), s.ok() ? "" : s.error().message.c_str());
        done = true;
    });
    QVERIFY(doc.isBusy());
    QTRY_VERIFY_WITH_TIMEOUT(done, 20000);
    QVERIFY(!doc.isBusy());
    QCOMPARE(replaced.count(), 1);
    QCOMPARE(busy.count(), 2);
    QVERIFY(progress.count() >= 1);
    QVERIFY(doc.session()->generated());
    QCOMPARE(doc.session()->frameCount(), 180);
    QVERIFY(!doc.isModified());
}

void TestDocument::editsUndoAndRedoExactly() {
    QTemporaryDir dir;
    StudioDocument doc;
    doc.open(writeClip(dir.path(), 8.0), kModel, 7);
    doc.waitForWorker();
    QVERIFY(doc.hasSession());
    const auto original = codes(doc);
    const MotionMatrix originalMotion = doc.session()->motion().data();
    QSignalSpy changed(&doc, &StudioDocument::tokensChanged);
    QSignalSpy modified(&doc, &StudioDocument::modifiedChanged);

    // Resample window 3 until it changes (a resample may draw the same code).
    int pushes = 0;
    while (doc.session()->tokens()[3].code == original[3] && pushes < 20) {
        QVERIFY(doc.resample({3}));
        ++pushes;
    }
    QVERIFY(doc.session()->tokens()[3].code != original[3]);
    QVERIFY(doc.isModified());
    QVERIFY(modified.count() >= 1);
    QVERIFY(doc.setPinned({4}, true));
    QVERIFY(doc.session()->tokens()[4].pinned);
    const auto edited = codes(doc);
    const MotionMatrix editedMotion = doc.session()->motion().data();

    doc.undoStack()->undo();  // the pin
    QVERIFY(!doc.session()->tokens()[4].pinned);
    while (doc.undoStack()->canUndo())
        doc.undoStack()->undo();
    QCOMPARE(codes(doc), original);
    QVERIFY(doc.session()->motion().data() == originalMotion);
    QVERIFY(!doc.isModified());
    while (doc.undoStack()->canRedo())
        doc.undoStack()->redo();
    QCOMPARE(codes(doc), edited);
    QVERIFY(doc.session()->tokens()[4].pinned);
    QVERIFY(doc.session()->motion().data() == editedMotion);
    QVERIFY(changed.count() >= 4);

    // Resampling a pinned window changes nothing and leaves no undo entry.
    const int entries = doc.undoStack()->count();
    doc.resample({4});
    QCOMPARE(doc.undoStack()->count(), entries);
    QVERIFY(doc.togglePinned({4, 5}));  // 5 unpinned: pins both
    QVERIFY(doc.session()->tokens()[5].pinned);
    QVERIFY(doc.togglePinned({4, 5}));  // all pinned: unpins both
    QVERIFY(!doc.session()->tokens()[4].pinned);
}

void TestDocument::editsAreRefusedWhileBusy() {
    QTemporaryDir dir;
    StudioDocument doc;
    const ClipSources clip = writeClip(dir.path(), 6.0);
    doc.open(clip, kModel, 7);
    doc.waitForWorker();
    doc.open(clip, kModel, 8);
    QVERIFY(doc.isBusy());
    QVERIFY(!doc.resample({1}));
    QCOMPARE(doc.undoStack()->count(), 0);
    doc.waitForWorker();
    QCOMPARE(doc.session()->seed(), uint64_t(8));
}

void TestDocument::badClipKeepsThePreviousSession() {
    QTemporaryDir dir;
    StudioDocument doc;
    doc.open(writeClip(dir.path(), 6.0), kModel, 7);
    doc.waitForWorker();
    const uint64_t seed = doc.session()->seed();
    ClipSources bad;
    bad.audio = (dir.path() + "/missing.wav").toStdString();
    QString error;
    doc.open(bad, kModel, 9, [&](const Status& s) {
        if (!s.ok())
            error = QString::fromStdString(s.error().message);
    });
    doc.waitForWorker();
    QVERIFY(error.contains("missing.wav"));
    QVERIFY(doc.hasSession());
    QCOMPARE(doc.session()->seed(), seed);
}

void TestDocument::projectSaveAndReopenAndRecovery() {
    QTemporaryDir dir;
    StudioDocument doc;
    doc.open(writeClip(dir.path(), 8.0), kModel, 5);
    doc.waitForWorker();
    doc.resample({2});
    doc.setToken(6, 3);
    doc.setPinned({7}, true);
    const MotionMatrix motion = doc.session()->motion().data();
    const QString path = dir.path() + "/take.lsproj";
    QVERIFY(doc.save(path).ok());
    QVERIFY(!doc.isModified());
    QCOMPARE(doc.projectPath(), path);

    StudioDocument reopened;
    bool ok = false;
    reopened.openProject(path, [&](const Status& s) { ok = s.ok(); });
    reopened.waitForWorker();
    QVERIFY(ok);
    QVERIFY(reopened.session()->motion().data() == motion);
    QCOMPARE(reopened.projectPath(), path);
    QVERIFY(!reopened.isModified());

    // An autosave reopened as a recovery is unsaved work: no path, marked modified.
    const QString autosave = dir.path() + "/recovery.lsproj";
    doc.setToken(8, 4);
    QVERIFY(doc.writeAutosave(autosave).ok());
    StudioDocument recovered;
    recovered.openProject(autosave, {}, true);
    recovered.waitForWorker();
    QVERIFY(recovered.hasSession());
    QCOMPARE(recovered.session()->tokens()[8].code, 4);
    QVERIFY(recovered.projectPath().isEmpty());
    QVERIFY(recovered.isModified());
}

void TestDocument::aLongClipIsShownFirstAndGeneratesTheRestInTheBackground() {
    QTemporaryDir dir;
    const ClipSources sources = writeClip(dir.path(), 100.0);  // 375 windows: a 256-window head
    StudioDocument doc;
    doc.setViewFace(std::make_shared<const ProxyHead>());
    QSignalSpy pending(&doc, &StudioDocument::generationPendingChanged);
    QSignalSpy cues(&doc, &StudioDocument::cuesFound);
    QSignalSpy tokens(&doc, &StudioDocument::tokensChanged);
    bool done = false;
    doc.open(sources, kModel, 3, [&](const Status& s) {
        QVERIFY2(s.ok(), s.ok() ? "" : s.error().message.c_str());
        // Shown with its first windows; the rest is generating.
        QCOMPARE(doc.session()->readyWindows(), 256);
        QVERIFY(doc.generationPending());
        QVERIFY(doc.session()->tokens()[255].code >= 0);
        QCOMPARE(doc.session()->tokens()[300].code, -1);
        QVERIFY(doc.views() && !doc.views()->cuesFound);
        done = true;
    });
    QTRY_VERIFY_WITH_TIMEOUT(done, 30000);
    QVERIFY(doc.isBusy());         // the rest, in the background
    QVERIFY(!doc.resample({10}));  // edits wait for it
    const Status early = doc.exportFlameJson(dir.filePath(QStringLiteral("early.json")));
    QVERIFY(!early.ok());
    QVERIFY2(early.error().message.find("not generated yet") != std::string::npos,
             early.error().message.c_str());
    QVERIFY(!doc.exportGltf(dir.filePath(QStringLiteral("early.glb"))).ok());
    QVERIFY(!QFile::exists(dir.filePath(QStringLiteral("early.glb"))));
    QTRY_VERIFY_WITH_TIMEOUT(pending.count() == 1, 60000);
    QCOMPARE(pending.first().first().toBool(), false);
    QVERIFY(!doc.generationPending());
    QCOMPARE(cues.count(), 1);
    QVERIFY(doc.views()->cuesFound && !doc.views()->cues.empty());
    QCOMPARE(tokens.count(), 1);
    QCOMPARE(int(tokens.first().first().value<std::vector<int>>().size()), 375 - 256);
    QVERIFY(!doc.isModified());  // generating the rest is not an edit
    QCOMPARE(doc.undoStack()->count(), 0);

    // The same track as the clip generated in one go.
    auto clip = Clip::load(sources);
    QVERIFY(clip.ok());
    auto bundle = ModelBundle::load(kModel.toStdString());
    QVERIFY(bundle.ok());
    auto whole = Session::create(std::make_shared<const Clip>(std::move(*clip)), *bundle,
                                 kModel.toStdString(), 3);
    QVERIFY(whole.ok());
    QVERIFY((*whole)->generate().ok());
    std::vector<int> expected;
    for (const auto& e : (*whole)->tokens())
        expected.push_back(e.code);
    QCOMPARE(codes(doc), expected);
    QVERIFY(doc.session()->motion().data() == (*whole)->motion().data());
    QVERIFY(doc.exportFlameJson(dir.filePath(QStringLiteral("whole.json"))).ok());
    // The interchange exports of the whole clip: a binary glTF and a Live Link Face take with a
    // row per frame.
    QVERIFY(doc.exportGltf(dir.filePath(QStringLiteral("whole.glb"))).ok());
    QFile glb(dir.filePath(QStringLiteral("whole.glb")));
    QVERIFY(glb.open(QIODevice::ReadOnly));
    QCOMPARE(glb.read(4), QByteArray("glTF"));
    QVERIFY(doc.exportLiveLinkCsv(dir.filePath(QStringLiteral("whole.csv"))).ok());
    QFile csv(dir.filePath(QStringLiteral("whole.csv")));
    QVERIFY(csv.open(QIODevice::ReadOnly | QIODevice::Text));
    QVERIFY(csv.readLine().startsWith("Timecode,BlendShapeCount,EyeBlinkLeft,"));
    int rows = 0;
    while (!csv.atEnd() && !csv.readLine().isEmpty())
        ++rows;
    QCOMPARE(rows, doc.session()->motion().frames());
    QVERIFY(doc.resample({300}));
}

QTEST_MAIN(TestDocument)
#include "tst_document.moc"
