#include "app/studio/codebookatlas.h"

#include "app/studio/studiodocument.h"

#include <algorithm>
#include <cmath>

#include <QCoreApplication>
#include <QImage>
#include <QPointer>
#include <QThread>

#include "core/base/progress.h"
#include "core/inspect/inspectreport.h"
#include "core/model/codebook.h"
#include "core/model/modelbundle.h"
#include "core/render/facerenderer.h"
#include "widgets/common/imageconvert.h"

namespace ls::studio {

namespace {

constexpr int kThumbnailSide = 84;
constexpr int kThumbnailFrames = 8;

Result<CodebookAtlasData> buildData(const std::string& modelPath, const FaceModel& face,
                                    const MotionSequence* groundTruth,
                                    const CodebookAtlasData* previous, Progress& progress) {
    LS_ASSIGN_OR_RETURN(auto bundle, ModelBundle::load(modelPath));
    CodebookAtlasData data;
    auto encodeTruth = [&]() {
        data.groundTruthTokens.clear();
        if (groundTruth && groundTruth->frames() >= bundle->config().vq.spanFrames) {
            auto tokens = encodeMotion(*bundle, *groundTruth);
            if (tokens.ok())
                data.groundTruthTokens = std::move(*tokens);
        }
    };
    if (previous && previous->modelPath.toStdString() == modelPath && previous->face == &face) {
        data = *previous;
        encodeTruth();
        progress.update(100, 100, "codebook");
        return data;
    }
    SubProgress atlasProgress(progress, 0, 40, 100);
    LS_ASSIGN_OR_RETURN(CodebookAtlas atlas, buildAtlas(*bundle, face, nullptr, {}, atlasProgress));
    data.modelPath = QString::fromStdString(modelPath);
    data.modelId = QString::fromStdString(atlas.modelId);
    data.face = &face;
    data.columns = {QStringLiteral("jaw range"),   QStringLiteral("lip mean"),
                    QStringLiteral("lip delta"),   QStringLiteral("pitch mean"),
                    QStringLiteral("pitch range"), QStringLiteral("yaw range"),
                    QStringLiteral("round trip")};
    encodeTruth();
    std::vector<std::vector<RgbaImage>> thumbs;
    RenderSettings settings;
    settings.width = settings.height = int(std::lround(kThumbnailSide / kFaceCropSide));
    auto renderer = FaceRenderer::create(face, settings);
    if (renderer.ok()) {
        SubProgress renderProgress(progress, 40, 60, 100);
        auto rendered = renderThumbnails(
            atlas,
            [&](const float* frame) {
                auto image = (*renderer)->renderFrame(frame);
                return image.ok() ? Result<RgbaImage>(cropFace(*image)) : image;
            },
            kThumbnailFrames, renderProgress);
        if (rendered.ok()) {
            thumbs = std::move(*rendered);
            data.thumbnails = true;
        } else if (rendered.error().code == ErrorCode::Cancelled) {
            return rendered.error();
        } else {
            data.note = QString::fromStdString(rendered.error().message);
        }
    } else {
        data.note = QString::fromStdString(renderer.error().message);
    }
    for (int c = 0; c < atlas.codes; ++c) {
        const CodeSummary& s = atlas.summaries[size_t(c)];
        widgets::CodebookEntry e;
        e.code = c;
        if (size_t(c) < thumbs.size())
            for (const RgbaImage& img : thumbs[size_t(c)])
                e.frames.push_back(widgets::toQImage(img));
        e.label = QString::fromStdString(s.label);
        e.mapPosition = QPointF(atlas.map.coordinates(c, 0), atlas.map.coordinates(c, 1));
        e.values = {s.jawRange,   s.lipMean,  s.lipDelta, s.pitchMean,
                    s.pitchRange, s.yawRange, s.roundTrip};
        data.entries.push_back(std::move(e));
    }
    data.snippets = std::move(atlas.snippets);
    progress.update(100, 100, "codebook");
    return data;
}

}  // namespace

CodebookAtlasBuilder::CodebookAtlasBuilder(QObject* parent) : QObject(parent) {}

CodebookAtlasBuilder::~CodebookAtlasBuilder() {
    m_pending = nullptr;
    cancel();
    if (m_thread) {
        m_thread->wait();
        delete m_thread;  // its finished() handler will not run any more
    }
}

void CodebookAtlasBuilder::cancel() {
    if (m_progress)
        m_progress->cancel();
}

void CodebookAtlasBuilder::wait() {
    while (m_thread || m_pending) {
        if (m_thread)
            m_thread->wait();
        QCoreApplication::sendPostedEvents();
        QCoreApplication::processEvents();
    }
}

void CodebookAtlasBuilder::build(const QString& modelPath, std::shared_ptr<const FaceModel> face,
                                 std::shared_ptr<const MotionSequence> groundTruth,
                                 std::shared_ptr<const CodebookAtlasData> previous) {
    const std::string model = modelPath.toStdString();
    m_pending = [this, model, face, groundTruth, previous]() {
        QPointer<CodebookAtlasBuilder> self(this);
        m_progress = std::make_shared<CallbackProgress>(
            [self](int64_t done, int64_t total, std::string_view) {
                const int percent = total > 0 ? int(100 * done / total) : 0;
                QMetaObject::invokeMethod(
                    self,
                    [self, percent]() {
                        if (self)
                            Q_EMIT self->progressChanged(percent);
                    },
                    Qt::QueuedConnection);
            });
        auto result = std::make_shared<Result<CodebookAtlasData>>(
            makeError(ErrorCode::Internal, "codebook atlas: not built"));
        auto progress = m_progress;
        m_thread = QThread::create([model, face, groundTruth, previous, progress, result]() {
            lowerCurrentThreadPriority();
            *result = buildData(model, *face, groundTruth.get(), previous.get(), *progress);
        });
        connect(m_thread, &QThread::finished, this, [this, result]() {
            m_thread->deleteLater();
            m_thread = nullptr;
            m_progress.reset();
            if (m_pending) {  // superseded: start the newer request, drop this result
                startNext();
                return;
            }
            if (result->ok())
                Q_EMIT ready(std::make_shared<const CodebookAtlasData>(std::move(**result)));
            else if (result->error().code != ErrorCode::Cancelled)
                Q_EMIT failed(QString::fromStdString(result->error().message));
        });
        m_thread->start();
    };
    if (m_thread)
        cancel();
    else
        startNext();
}

void CodebookAtlasBuilder::startNext() {
    auto next = std::move(m_pending);
    m_pending = nullptr;
    if (next)
        next();
}

}  // namespace ls::studio
