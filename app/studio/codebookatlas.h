#pragma once

#include <functional>
#include <memory>
#include <vector>

#include <QObject>
#include <QString>
#include <QStringList>

#include "core/base/result.h"
#include "core/face/facemodel.h"
#include "core/motion/motionsequence.h"
#include "widgets/codebook/codebookentry.h"

class QThread;

namespace ls {
class CallbackProgress;
}

namespace ls::studio {

// What the Codebook dock shows for one model: an entry per code (rendered thumbnail frames,
// label, map position, summary values) and the decoded snippets the 3D view previews.
struct CodebookAtlasData {
    QString modelPath, modelId;
    const FaceModel* face = nullptr;  // identity only: the face the thumbnails show
    QStringList columns;              // summary column names, matching CodebookEntry::values
    std::vector<widgets::CodebookEntry> entries;
    std::vector<MotionSequence> snippets;  // K, denormalised
    // Ground-truth listener tokens of the clip (empty without ground truth): the dock's
    // "encoded usage".
    std::vector<int> groundTruthTokens;
    bool thumbnails = false;  // false: rendering was unavailable (the message says why)
    QString note;
};

// Builds CodebookAtlasData on its own thread (core/inspect's atlas over a private copy of the
// bundle, thumbnails rendered offscreen by core/render), independent of the document's worker
// so editing goes on meanwhile. A newer request supersedes a running one.
class CodebookAtlasBuilder final : public QObject {
    Q_OBJECT
public:
    explicit CodebookAtlasBuilder(QObject* parent = nullptr);
    ~CodebookAtlasBuilder() override;

    // `groundTruth` may be null. Results arrive through ready() / failed() on the GUI thread.
    // When `previous` was built for the same model and face, only the ground-truth tokens are
    // computed again (a new clip), the rest is reused.
    void build(const QString& modelPath, std::shared_ptr<const FaceModel> face,
               std::shared_ptr<const MotionSequence> groundTruth,
               std::shared_ptr<const CodebookAtlasData> previous = nullptr);
    bool isRunning() const { return m_thread != nullptr; }
    void cancel();
    // Blocks until the running build ends and its result was delivered (tests, quitting).
    void wait();

Q_SIGNALS:
    void ready(std::shared_ptr<const ls::studio::CodebookAtlasData> data);
    void failed(const QString& message);
    void progressChanged(int percent);

private:
    void startNext();

    QThread* m_thread = nullptr;
    std::shared_ptr<CallbackProgress> m_progress;
    std::function<void()> m_pending;
};

}  // namespace ls::studio
