// codebook-gallery: the screenshots docs/images/codebook-dock.png and docs/images/heatmap.png
// from the shipped studio model on a small synthetic corpus (docs/inspector.md):
//   xvfb-run -a build/tests/widgets/codebook-gallery <out folder> [model.lsm]
// The dock is filled from core/inspect's atlas with snippets rendered by core/render; the
// heatmap is the timeline panel of a generated 60 s synthetic clip with the predictor's
// windows x top codes row.
#include <QApplication>
#include <QDir>
#include <QImage>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "app/studio/studiostyle.h"
#include "core/audio/melspectrogram.h"
#include "core/face/proxyhead.h"
#include "core/inspect/clipdistribution.h"
#include "core/inspect/inspectreport.h"
#include "core/model/generator.h"
#include "core/model/modelbundle.h"
#include "core/motion/l2ldataset.h"
#include "core/render/facerenderer.h"
#include "core/synth/conversation.h"
#include "core/synth/corpus.h"
#include "core/synth/synthconfig.h"
#include "tests/widgets/widgettestutil.h"
#include "widgets/codebook/codebookdock.h"
#include "widgets/common/imageconvert.h"
#include "widgets/common/timeaxis.h"
#include "widgets/timeline/probabilityheatmap.h"
#include "widgets/timeline/timelinepanel.h"
#include "widgets/timeline/tokentimeline.h"
#include "widgets/waveform/waveformview.h"

using namespace ls;
using namespace ls::widgets;

namespace {

int fail(const std::string& message) {
    std::fprintf(stderr, "codebook-gallery: %s\n", message.c_str());
    return 1;
}

}  // namespace

int main(int argc, char** argv) {
    QApplication app(argc, argv);
    ls::studio::applyStudioStyle(app);
    if (argc < 2) {
        std::fprintf(stderr, "usage: codebook-gallery <out folder> [model.lsm]\n");
        return 2;
    }
    const QString out = QString::fromLocal8Bit(argv[1]);
    QDir().mkpath(out);
    const std::string modelPath =
        argc > 2 ? argv[2] : std::string(LS_SOURCE_DIR) + "/models/studio.lsm";
    auto bundle = ModelBundle::load(modelPath);
    if (!bundle.ok())
        return fail(bundle.error().message);
    const auto start = std::chrono::steady_clock::now();

    // A small synthetic corpus: the test split gives usage and contexts.
    SynthConfig config;
    config.trainConversations = 1;
    config.testConversations = 3;
    const std::string corpus =
        (std::filesystem::temp_directory_path() / "codebook-gallery-corpus").string();
    if (auto s = writeCorpus(config, 11, corpus); !s.ok())
        return fail(s.error().message);
    auto split = readL2LSplit(corpus, "test");
    if (!split.ok())
        return fail(split.error().message);

    ProxyHead face;
    auto atlas = buildAtlas(**bundle, face, &*split);
    if (!atlas.ok())
        return fail(atlas.error().message);
    RenderSettings settings;
    settings.width = settings.height = int(std::lround(84 / kFaceCropSide));
    auto renderer = FaceRenderer::create(face, settings);
    if (!renderer.ok())
        return fail(renderer.error().message);
    auto thumbs = renderThumbnails(
        *atlas,
        [&](const float* frame) {
            auto image = (*renderer)->renderFrame(frame);
            return image.ok() ? Result<RgbaImage>(cropFace(*image)) : image;
        },
        8);
    if (!thumbs.ok())
        return fail(thumbs.error().message);

    // The clip: one more synthetic conversation, generated with the model.
    const Conversation conv = generateConversation(config, 12345);
    const int frames = conv.speaker.frames();
    const Eigen::MatrixXf mel =
        MelSpectrogram((*bundle)->config().audio).computeForMotion(conv.speakerAudio, frames);
    auto generator = Generator::create(*bundle, mel, &conv.speaker, 7);
    if (!generator.ok())
        return fail(generator.error().message);
    if (auto s = generator->generate(); !s.ok())
        return fail(s.error().message);
    const Eigen::MatrixXf matrix = clipDistributionMatrix(*generator);

    // The dock.
    const CodeUsage& u = atlas->usage;
    std::vector<CodebookEntry> entries;
    for (int c = 0; c < atlas->codes; ++c) {
        const CodeSummary& s = atlas->summaries[size_t(c)];
        CodebookEntry e;
        e.code = c;
        for (const RgbaImage& img : (*thumbs)[size_t(c)])
            e.frames.push_back(toQImage(img));
        e.label = QString::fromStdString(s.label);
        e.encodedShare = double(u.encoded[size_t(c)]) / std::max<int64_t>(u.encodedWindows, 1);
        e.predictedShare =
            double(u.predicted[size_t(c)]) / std::max<int64_t>(u.predictedWindows, 1);
        e.mapPosition = QPointF(atlas->map.coordinates(c, 0), atlas->map.coordinates(c, 1));
        e.values = {s.jawRange, s.lipMean, s.lipDelta, s.pitchRange, s.yawRange, s.roundTrip};
        entries.push_back(std::move(e));
    }
    CodebookDock dock;
    dock.setSummaryColumns(
        {"jaw range", "lip mean", "lip delta", "pitch range", "yaw range", "round trip"});
    dock.setEntries(std::move(entries));
    dock.setCaption(QString("%1 \u00b7 %2 codes \u00b7 usage over %3 test windows")
                        .arg(QString::fromStdString(atlas->modelId))
                        .arg(atlas->codes)
                        .arg(u.encodedWindows));
    dock.sortBy(CodebookDock::ByEncodedUsage, Qt::DescendingOrder);
    // Select the code the generated clip uses most among the first rows of the grid.
    std::vector<int> clipCount(size_t(atlas->codes), 0);
    for (const TokenEntry& t : generator->tokens())
        if (t.code >= 0 && t.code < atlas->codes)
            ++clipCount[size_t(t.code)];
    const std::vector<int> shown = dock.displayOrder();
    int selected = shown.front();
    for (size_t i = 0; i < std::min<size_t>(shown.size(), 24); ++i)
        if (clipCount[size_t(shown[i])] > clipCount[size_t(selected)])
            selected = shown[i];
    dock.setSelectedCode(selected);
    const int occurrences = clipCount[size_t(selected)];
    dock.setOccurrences(occurrences);
    bool ok = test::saveGrab(&dock, out + "/codebook-dock.png", QSize(1100, 640));

    // The heatmap under the token row of the generated clip, ~20 s in view.
    TimeAxis axis;
    axis.setFps(kDefaultFps);
    axis.setFrameCount(frames);
    WindowAlternatives alternatives;
    std::vector<int> chosen;
    for (int w = 0; w < int(matrix.rows()); ++w) {
        std::vector<int> order(static_cast<size_t>(matrix.cols()));
        for (int c = 0; c < int(matrix.cols()); ++c)
            order[size_t(c)] = c;
        std::partial_sort(order.begin(), order.begin() + 10, order.end(),
                          [&](int a, int b) { return matrix(w, a) > matrix(w, b); });
        std::vector<TokenAlternative> row;
        for (int i = 0; i < 10; ++i)
            row.push_back({order[size_t(i)], matrix(w, order[size_t(i)])});
        alternatives.push_back(row);
        chosen.push_back(generator->tokens()[size_t(w)].code);
    }
    TimelinePanel panel(&axis);
    panel.waveform()->setAudio(conv.speakerAudio);
    panel.tokens()->setTokens(generator->tokens());
    panel.tokens()->setAlternatives(alternatives);
    panel.tokens()->setCodebookSize(atlas->codes);
    panel.heatmap()->setMaxRows(10);
    panel.heatmap()->setData(alternatives, chosen);
    panel.setHeatmapVisible(true);
    axis.setVisibleRange(0, 600);
    axis.setPlayheadFrame(212);
    ok &= test::saveGrab(&panel, out + "/heatmap.png", QSize(1400, 330));

    std::printf(
        "codebook: %d codes, decode/re-encode %.1f%%, %lld test windows, perplexity "
        "%.1f / %.1f, %zu dead; clip %d windows; %.1f s\n",
        atlas->codes, 100 * roundTripRate(atlas->summaries),
        static_cast<long long>(u.encodedWindows), u.encodedPerplexity, u.predictedPerplexity,
        u.dead.size(), int(matrix.rows()),
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    std::filesystem::remove_all(corpus);
    return ok ? 0 : 1;
}
