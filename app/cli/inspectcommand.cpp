// listener-cli inspect: the codebook inspector's report (docs/inspector.md). Decodes every code
// of a bundle's codebook, summarises and labels it, counts usage over a dataset split, maps the
// code vectors with PCA and renders a contact sheet of the code snippets with the proxy head.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/cli/cliprogress.h"
#include "app/cli/commands.h"
#include "core/face/proxyhead.h"
#include "core/inspect/inspectreport.h"
#include "core/model/modelbundle.h"
#include "core/motion/l2ldataset.h"
#include "core/render/facerenderer.h"

namespace fs = std::filesystem;

namespace ls::cli {

namespace {

struct InspectOptions {
    std::string model, data, split = "test", out;
    int thumbSize = 96, contexts = 5, neighbours = 5;
    uint64_t seed = 1;
    bool noRender = false;
};

int fail(const std::string& message) {
    std::fprintf(stderr, "listener-cli inspect: %s\n", message.c_str());
    return 1;
}

int runInspect(const InspectOptions& o) {
    const auto start = std::chrono::steady_clock::now();
    auto bundle = ModelBundle::load(o.model);
    if (!bundle.ok())
        return fail(bundle.error().message);
    if ((*bundle)->config().predictor.noVq)
        return fail(o.model + ": a NoVQ model has no codebook to inspect");
    std::unique_ptr<L2LSplit> split;
    std::string splitName;
    if (!o.data.empty()) {
        std::string which = o.split;
        if (!fs::exists(fs::path(o.data) / which) && fs::exists(fs::path(o.data) / "train"))
            which = "train";
        auto read = readL2LSplit(o.data, which);
        if (!read.ok())
            return fail(read.error().message);
        split = std::make_unique<L2LSplit>(std::move(*read));
        splitName = (fs::path(o.data) / which).string();
    }
    ProxyHead face;
    CliProgress progress;
    AtlasOptions options;
    options.contextsPerCode = o.contexts;
    options.neighbours = o.neighbours;
    options.seed = o.seed;
    auto atlas = buildAtlas(**bundle, face, split.get(), options, progress);
    if (!atlas.ok())
        return fail(atlas.error().message);
    atlas->dataSplit = splitName;

    std::vector<RgbaImage> sheet;
    std::string note;
    if (!o.noRender) {
        RenderSettings settings;
        settings.width = settings.height = int(std::lround(o.thumbSize / kFaceCropSide));
        auto renderer = FaceRenderer::create(face, settings);
        if (!renderer.ok()) {
            std::fprintf(stderr, "listener-cli inspect: no contact sheet: %s\n",
                         renderer.error().message.c_str());
            note = "No contact sheet: " + renderer.error().message;
        } else {
            auto thumbs = renderThumbnails(
                *atlas,
                [&](const float* frame) {
                    auto image = (*renderer)->renderFrame(frame);
                    return image.ok() ? Result<RgbaImage>(cropFace(*image)) : image;
                },
                1, progress);
            if (!thumbs.ok())
                return fail(thumbs.error().message);
            for (auto& t : *thumbs)
                sheet.push_back(std::move(t.front()));
        }
    } else {
        note = "No contact sheet (--no-render).";
    }
    auto files = writeInspectReport(*atlas, sheet, o.out, note);
    if (!files.ok())
        return fail(files.error().message);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("model %s: %d codes, decode/re-encode %.1f%%\n", atlas->modelId.c_str(),
                atlas->codes, 100.0 * roundTripRate(atlas->summaries));
    if (atlas->hasUsage)
        std::printf(
            "usage over %s: %lld windows, perplexity %.1f encoded / %.1f predicted, %zu "
            "dead, %zu rare\n",
            splitName.c_str(), static_cast<long long>(atlas->usage.encodedWindows),
            atlas->usage.encodedPerplexity, atlas->usage.predictedPerplexity,
            atlas->usage.dead.size(), atlas->usage.rare.size());
    for (const std::string& f : files->written)
        std::printf("wrote %s\n", f.c_str());
    std::printf("inspect took %.1f s\n", seconds);
    return 0;
}

}  // namespace

void addInspectCommand(CLI::App& app, int& exitCode) {
    auto o = std::make_shared<InspectOptions>();
    CLI::App* cmd = app.add_subcommand(
        "inspect", "Report on a model's codebook: code summaries, usage, map, contact sheet");
    cmd->add_option("-m,--model", o->model, "Model bundle (models/*.lsm)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("-d,--data", o->data, "L2L channel folder for usage and speaker contexts")
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--split", o->split, "Split of --data (train when it has no such split)")
        ->capture_default_str();
    cmd->add_option("-o,--out", o->out, "Report folder (report.md + PNG images + atlas.json)")
        ->required();
    cmd->add_option("--thumb-size", o->thumbSize, "Contact sheet thumbnail size in pixels")
        ->check(CLI::Range(16, 512))
        ->capture_default_str();
    cmd->add_option("--contexts", o->contexts, "Top speaker contexts per code")
        ->check(CLI::Range(0, 100))
        ->capture_default_str();
    cmd->add_option("--neighbours", o->neighbours, "Nearest codes listed per code")
        ->check(CLI::Range(0, 50))
        ->capture_default_str();
    cmd->add_option("-s,--seed", o->seed, "Seed of the predictor's sampled usage")
        ->capture_default_str();
    cmd->add_flag("--no-render", o->noRender, "Skip the contact sheet (no X display needed)");
    cmd->callback([o, &exitCode]() { exitCode = runInspect(*o); });
}

}  // namespace ls::cli
