#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/base/image.h"
#include "core/base/progress.h"
#include "core/base/result.h"
#include "core/face/facemodel.h"
#include "core/inspect/codemap.h"
#include "core/inspect/codesummary.h"
#include "core/inspect/codeusage.h"
#include "core/inspect/speakercontext.h"
#include "core/inspect/vqroundtrip.h"
#include "core/model/modelbundle.h"
#include "core/motion/l2ldataset.h"

namespace ls {

// Everything the inspector knows about one bundle (and optionally one dataset split): what the
// CLI's report and the studio's Codebook dock show (docs/inspector.md).
struct CodebookAtlas {
    std::string modelId;
    int codes = 0;
    std::vector<CodeSummary> summaries;    // K
    std::vector<MotionSequence> snippets;  // K, denormalised
    CodeMap map;
    bool hasUsage = false;  // false without a dataset
    CodeUsage usage;
    std::string dataSplit;                              // e.g. "<folder>/test"
    std::vector<std::vector<SpeakerContext>> contexts;  // K rows of top contexts (with data)
    bool hasRoundTrip = false;                          // with data
    VqRoundTrip roundTrip;
};

struct AtlasOptions {
    int neighbours = 5;
    int contextsPerCode = 5;
    uint64_t seed = 1;  // for the predictor's sampled usage
    LabelThresholds thresholds;
};

// Builds the atlas; `split` may be null (no usage, no contexts). Unsupported for NoVQ models.
// The predictor's usage samples with the bundle's sampling config (temperature, top-p).
Result<CodebookAtlas> buildAtlas(const ModelBundle& bundle, const FaceModel& face,
                                 const L2LSplit* split, const AtlasOptions& options = {},
                                 Progress& progress = nullProgress());

// Renders `framesPerCode` evenly spaced frames of each code's snippet (K rows) with `render`
// (a FaceRenderer's renderFrame, passed as a function so this header stays VTK-free).
using FrameRenderer = std::function<Result<RgbaImage>(const float* frame)>;
Result<std::vector<std::vector<RgbaImage>>> renderThumbnails(const CodebookAtlas& atlas,
                                                             const FrameRenderer& render,
                                                             int framesPerCode,
                                                             Progress& progress = nullProgress());

// The face region of a FaceRenderer frame (whose camera frames crown to neck): a square of
// kFaceCropSide of the image's width centred at (0.5, 0.47) of its size, clipped to the image.
// Render at thumbnail size / kFaceCropSide to get thumbnails of that size.
inline constexpr double kFaceCropSide = 0.78;
RgbaImage cropFace(const RgbaImage& render);

// Report images (docs/inspector.md, "Report").
RgbaImage drawUsageHistogram(const CodebookAtlas& atlas, int width = 960, int height = 300);
RgbaImage drawCodeMap(const CodebookAtlas& atlas, int size = 560);
// Thumbnails (one image per code, all the same size) in a grid of `columns`, code ids on top.
RgbaImage drawContactSheet(const std::vector<RgbaImage>& thumbnails, int columns = 16);

// Writes <outDir>/report.md, usage.png, map.png, contact-sheet.png (when `thumbnails` is not
// empty; one per code) and atlas.json (all the numbers). Creates outDir. Errors name the file.
struct ReportFiles {
    std::vector<std::string> written;  // paths, in order
};
Result<ReportFiles> writeInspectReport(const CodebookAtlas& atlas,
                                       const std::vector<RgbaImage>& thumbnails,
                                       const std::string& outDir, const std::string& note = {});

}  // namespace ls
