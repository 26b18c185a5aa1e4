#include "core/inspect/inspectreport.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/base/fileio.h"
#include "core/base/json.h"
#include "core/model/codebook.h"
#include "core/plot/canvas.h"
#include "core/plot/png.h"

namespace fs = std::filesystem;

namespace ls {

namespace {

const PlotCanvas::Colour kBackground{34, 35, 38}, kAxis{150, 150, 156}, kText{220, 220, 224},
    kEncoded{92, 160, 230}, kPredicted{240, 150, 70}, kDead{200, 70, 70};

std::string fixed(double v, int digits = 3) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

// The report's "VQ round trip" section: rotation, jaw and the most varied expression channels.
std::string roundTripSection(const VqRoundTrip& r) {
    constexpr int kExpressionRows = 8;
    std::vector<int> rows;
    std::vector<int> expression;
    for (int c = 0; c < kRotationOffset; ++c)
        expression.push_back(c);
    std::sort(expression.begin(), expression.end(), [&](int a, int b) {
        return r.channels[size_t(a)].inputStd > r.channels[size_t(b)].inputStd;
    });
    for (int c = kRotationOffset; c < kMotionDims; ++c)
        rows.push_back(c);
    rows.insert(rows.end(), expression.begin(),
                expression.begin() + std::min<size_t>(kExpressionRows, expression.size()));
    double restIn = 0, restOut = 0;
    for (size_t i = kExpressionRows; i < expression.size(); ++i) {
        restIn += std::pow(r.channels[size_t(expression[i])].inputStd, 2);
        restOut += std::pow(r.channels[size_t(expression[i])].decodedStd, 2);
    }
    std::ostringstream md;
    md << "## VQ round trip\n\nThe split's " << r.sequences << " listener sequences encoded to "
       << "their tokens and decoded again (" << r.framesPerSequence
       << " frames each): the best any predictor over this codebook can do. Raw FLAME units; a "
          "decoded std well below the input's means the codebook flattens that channel.\n\n"
          "| channel | input std | decoded std | ratio | correlation | mean abs error |\n"
          "| --- | ---: | ---: | ---: | ---: | ---: |\n";
    for (int c : rows) {
        const ChannelRoundTrip& ch = r.channels[size_t(c)];
        md << "| " << motionChannelName(c) << " | " << fixed(ch.inputStd, 4) << " | "
           << fixed(ch.decodedStd, 4) << " | "
           << (ch.inputStd > 0 ? fixed(ch.decodedStd / ch.inputStd, 2) : std::string("-")) << " | "
           << fixed(ch.correlation, 2) << " | " << fixed(ch.meanAbsError, 4) << " |\n";
    }
    if (expression.size() > size_t(kExpressionRows))
        md << "\nThe other " << expression.size() - kExpressionRows
           << " expression channels together: input std " << fixed(std::sqrt(restIn), 4)
           << ", decoded " << fixed(std::sqrt(restOut), 4) << " (root of summed variances).\n";
    md << "\n";
    return md.str();
}

}  // namespace

Result<CodebookAtlas> buildAtlas(const ModelBundle& bundle, const FaceModel& face,
                                 const L2LSplit* split, const AtlasOptions& options,
                                 Progress& progress) {
    CodebookAtlas atlas;
    atlas.modelId = bundle.id();
    atlas.codes = bundle.config().vq.codebookSize;
    progress.update(0, 4, "decoding codes");
    LS_ASSIGN_OR_RETURN(atlas.summaries,
                        summariseCodes(bundle, face, &atlas.snippets, options.thresholds));
    atlas.map = computeCodeMap(codebookVectors(bundle), options.neighbours);
    if (!split)
        return atlas;
    progress.update(1, 4, "encoding listener motion");
    LS_ASSIGN_OR_RETURN(std::vector<std::vector<int>> tokens, encodeListenerSplit(bundle, *split));
    if (progress.isCancelled())
        return makeError(ErrorCode::Cancelled, "inspection cancelled");
    progress.update(2, 4, "predicting windows");
    LS_ASSIGN_OR_RETURN(
        SplitDistributions d,
        predictSplit(bundle, *split, tokens, bundle.config().sampling.temperature, progress));
    progress.update(3, 4, "usage and contexts");
    atlas.usage = computeUsage(atlas.codes, tokens, d, bundle.config().sampling.topP, options.seed,
                               bundle.config().vq.faceCodes);
    atlas.hasUsage = true;
    LS_ASSIGN_OR_RETURN(atlas.roundTrip, vqRoundTrip(bundle, *split, tokens));
    atlas.hasRoundTrip = true;
    const EnergyTable energies = computeEnergies(*split, d);
    atlas.contexts.resize(size_t(atlas.codes));
    for (int c = 0; c < atlas.codes; ++c)
        atlas.contexts[size_t(c)] =
            topContexts(c, options.contextsPerCode, *split, d, tokens, energies);
    progress.update(4, 4, "done");
    return atlas;
}

Result<std::vector<std::vector<RgbaImage>>> renderThumbnails(const CodebookAtlas& atlas,
                                                             const FrameRenderer& render,
                                                             int framesPerCode,
                                                             Progress& progress) {
    std::vector<std::vector<RgbaImage>> out(atlas.snippets.size());
    const int n = std::max(framesPerCode, 1);
    for (size_t c = 0; c < atlas.snippets.size(); ++c) {
        const MotionSequence& s = atlas.snippets[c];
        for (int i = 0; i < n && s.frames() > 0; ++i) {
            // Evenly spaced; a single frame is the middle one.
            const int t =
                n == 1 ? s.frames() / 2 : int(std::lround(i * (s.frames() - 1.0) / (n - 1)));
            LS_ASSIGN_OR_RETURN(RgbaImage image, render(s.data().row(t).data()));
            out[c].push_back(std::move(image));
        }
        progress.update(int64_t(c + 1), int64_t(out.size()), "rendering codes");
        if (progress.isCancelled())
            return makeError(ErrorCode::Cancelled, "rendering cancelled");
    }
    return out;
}

RgbaImage cropFace(const RgbaImage& render) {
    const int side = std::max(1, int(std::lround(kFaceCropSide * render.width)));
    const int x0 = std::clamp(int(std::lround(0.5 * render.width - 0.5 * side)), 0,
                              std::max(0, render.width - side));
    const int y0 = std::clamp(int(std::lround(0.47 * render.height - 0.5 * side)), 0,
                              std::max(0, render.height - side));
    RgbaImage out;
    out.width = std::min(side, render.width);
    out.height = std::min(side, render.height);
    out.pixels.resize(size_t(out.width) * size_t(out.height) * 4);
    for (int y = 0; y < out.height; ++y)
        std::copy_n(render.pixels.data() + (size_t(y0 + y) * size_t(render.width) + size_t(x0)) * 4,
                    size_t(out.width) * 4, out.pixels.data() + size_t(y) * size_t(out.width) * 4);
    return out;
}

RgbaImage drawUsageHistogram(const CodebookAtlas& atlas, int width, int height) {
    PlotCanvas canvas(width, height, kBackground);
    const int left = 40, right = 12, top = 26, bottom = 24;
    const int plotW = width - left - right, plotH = height - top - bottom;
    canvas.text(left, 6, "CODE USAGE (SHARE OF WINDOWS)", kText, 2);
    const int legend = width - right - 260;
    canvas.fillRect(legend, 8, 10, 10, kEncoded);
    canvas.text(legend + 14, 9, "ENCODED", kText, 1);
    canvas.fillRect(legend + 80, 8, 10, 10, kPredicted);
    canvas.text(legend + 94, 9, "PREDICTED", kText, 1);
    canvas.fillRect(legend + 170, 8, 10, 10, kDead);
    canvas.text(legend + 184, 9, "DEAD", kText, 1);
    const int k = atlas.codes;
    if (!atlas.hasUsage || k == 0) {
        canvas.text(left, top + plotH / 2, "NO DATASET GIVEN", kText, 2);
        return canvas.image();
    }
    const CodeUsage& u = atlas.usage;
    std::vector<double> e(static_cast<size_t>(k)), p(static_cast<size_t>(k));
    double peak = 1e-9;
    for (int c = 0; c < k; ++c) {
        e[size_t(c)] = u.encodedWindows ? double(u.encoded[size_t(c)]) / u.encodedWindows : 0;
        p[size_t(c)] = u.predictedWindows ? double(u.predicted[size_t(c)]) / u.predictedWindows : 0;
        peak = std::max({peak, e[size_t(c)], p[size_t(c)]});
    }
    canvas.line(left, top + plotH, left + plotW, top + plotH, kAxis);
    canvas.line(left, top, left, top + plotH, kAxis);
    canvas.text(2, top, fixed(100 * peak, 1), kText, 1);
    canvas.text(2, top + plotH - 5, "0", kText, 1);
    const double slot = double(plotW) / k;
    const int barW = std::max(1, int(slot / 2) - (slot >= 4 ? 1 : 0));
    for (int c = 0; c < k; ++c) {
        const int x = left + 1 + int(c * slot);
        const int he = int(std::lround(plotH * e[size_t(c)] / peak));
        const int hp = int(std::lround(plotH * p[size_t(c)] / peak));
        canvas.fillRect(x, top + plotH - he, barW, he, kEncoded);
        canvas.fillRect(x + barW, top + plotH - hp, barW, hp, kPredicted);
        if (u.encoded[size_t(c)] == 0)
            canvas.fillRect(x, top + plotH + 2, std::max(2, 2 * barW), 4, kDead);
        if (c % 16 == 0)
            canvas.text(x, top + plotH + 10, std::to_string(c), kText, 1);
    }
    return canvas.image();
}

RgbaImage drawCodeMap(const CodebookAtlas& atlas, int size) {
    PlotCanvas canvas(size, size, kBackground);
    canvas.text(8, 6, "CODE VECTORS: PCA 1 / PCA 2", kText, 2);
    const Eigen::MatrixX2f& xy = atlas.map.coordinates;
    if (xy.rows() == 0)
        return canvas.image();
    const int margin = 30;
    const float minX = xy.col(0).minCoeff(), maxX = xy.col(0).maxCoeff();
    const float minY = xy.col(1).minCoeff(), maxY = xy.col(1).maxCoeff();
    const float span = std::max({maxX - minX, maxY - minY, 1e-6f});
    const float cx = 0.5f * (minX + maxX), cy = 0.5f * (minY + maxY);
    const int plot = size - 2 * margin;
    canvas.line(margin, size - margin, size - margin, size - margin, kAxis);
    canvas.line(margin, margin, margin, size - margin, kAxis);
    canvas.text(size - margin - 40, size - margin + 8,
                "PC1 " + fixed(100 * atlas.map.explained[0], 0) + "%", kText, 1);
    canvas.text(4, margin - 10, "PC2 " + fixed(100 * atlas.map.explained[1], 0) + "%", kText, 1);
    for (Eigen::Index c = 0; c < xy.rows(); ++c) {
        const int x = margin + int(std::lround((0.5f + (xy(c, 0) - cx) / span) * plot));
        const int y = size - margin - int(std::lround((0.5f + (xy(c, 1) - cy) / span) * plot));
        const bool dead = atlas.hasUsage && size_t(c) < atlas.usage.encoded.size() &&
                          atlas.usage.encoded[size_t(c)] == 0;
        int radius = 3;
        if (atlas.hasUsage && atlas.usage.encodedWindows > 0)
            radius = 2 + int(std::lround(std::sqrt(80.0 * double(atlas.usage.encoded[size_t(c)]) /
                                                   double(atlas.usage.encodedWindows))));
        canvas.dot(x, y, std::min(radius, 8), dead ? kDead : PlotCanvas::codeColour(int(c)));
        canvas.text(x + 4, y - 7, std::to_string(c), kText, 1);
    }
    return canvas.image();
}

RgbaImage drawContactSheet(const std::vector<RgbaImage>& thumbnails, int columns) {
    if (thumbnails.empty())
        return PlotCanvas(1, 1, kBackground).image();
    const int tw = thumbnails.front().width, th = thumbnails.front().height;
    const int cols = std::max(1, std::min<int>(columns, int(thumbnails.size())));
    const int rows = (int(thumbnails.size()) + cols - 1) / cols;
    const int label = 12;
    PlotCanvas canvas(cols * (tw + 2) + 2, rows * (th + label + 2) + 2, kBackground);
    for (size_t i = 0; i < thumbnails.size(); ++i) {
        const int x = 2 + int(i % size_t(cols)) * (tw + 2);
        const int y = 2 + int(i / size_t(cols)) * (th + label + 2);
        canvas.fillRect(x, y, tw, label, PlotCanvas::codeColour(int(i)));
        canvas.text(x + 3, y + 3, std::to_string(i), {20, 20, 20}, 1);
        canvas.blit(thumbnails[i], x, y + label);
    }
    return canvas.image();
}

Result<ReportFiles> writeInspectReport(const CodebookAtlas& atlas,
                                       const std::vector<RgbaImage>& thumbnails,
                                       const std::string& outDir, const std::string& note) {
    LS_TRY(makeDirectories(outDir));
    ReportFiles files;
    auto path = [&](const std::string& name) { return (fs::path(outDir) / name).string(); };
    LS_TRY(writePng(path("usage.png"), drawUsageHistogram(atlas)));
    files.written.push_back(path("usage.png"));
    LS_TRY(writePng(path("map.png"), drawCodeMap(atlas)));
    files.written.push_back(path("map.png"));
    if (!thumbnails.empty()) {
        LS_TRY(writePng(path("contact-sheet.png"), drawContactSheet(thumbnails)));
        files.written.push_back(path("contact-sheet.png"));
    }

    const CodeUsage& u = atlas.usage;
    std::ostringstream md;
    md << "# Codebook report: " << atlas.modelId << "\n\n";
    md << "K = " << atlas.codes
       << " codes. Decode/re-encode: " << fixed(100 * roundTripRate(atlas.summaries), 1)
       << "% of the codes come back as themselves (docs/inspector.md).\n\n";
    if (!note.empty())
        md << note << "\n\n";
    if (atlas.hasUsage) {
        md << "Data: " << atlas.dataSplit << ". " << u.encodedWindows
           << " ground-truth windows encoded (perplexity " << fixed(u.encodedPerplexity, 1) << "), "
           << u.predictedWindows << " predictor windows sampled (perplexity "
           << fixed(u.predictedPerplexity, 1) << "). Dead codes: " << u.dead.size()
           << ", rare codes (under " << fixed(kRareShare, 1)
           << " of a uniform share): " << u.rare.size() << ".\n\n";
    } else {
        md << "No dataset given: usage and speaker contexts are left out (use --data).\n\n";
    }
    md << "## Usage\n\n![usage](usage.png)\n\n";
    if (atlas.hasUsage) {
        auto list = [&](const std::vector<int>& codes) {
            std::string s;
            for (int c : codes)
                s += (s.empty() ? "" : ", ") + std::to_string(c);
            return s.empty() ? std::string("none") : s;
        };
        md << "Dead: " << list(u.dead) << ".\n\nRare: " << list(u.rare) << ".\n\n";
    }
    if (atlas.hasRoundTrip)
        md << roundTripSection(atlas.roundTrip);
    md << "## Map\n\nPCA of the code vectors (PC1 " << fixed(100 * atlas.map.explained[0], 1)
       << "%, PC2 " << fixed(100 * atlas.map.explained[1], 1)
       << "% of the variance); dot area follows usage, red = dead.\n\n![map](map.png)\n\n";
    if (!thumbnails.empty())
        md << "## Contact sheet\n\nThe middle frame of each code's snippet (proxy head).\n\n"
              "![contact sheet](contact-sheet.png)\n\n";
    md << "## Codes\n\nAngles in rad, lip curvature in mouth widths above neutral; usage as "
          "share of windows (encoded / predicted).\n\n";
    md << "| code | label | jaw mean | jaw range | lip mean | lip delta | pitch range | pitch "
          "speed | yaw range | top expression | round trip | encoded | predicted | neighbours "
          "|\n";
    md << "|---:|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---|\n";
    for (const CodeSummary& s : atlas.summaries) {
        std::string dom, nb;
        for (size_t i = 0; i < s.dominant.size(); ++i)
            dom += (i ? ", " : "") + std::string("e") + std::to_string(s.dominant[i]) + " " +
                   fixed(s.dominantValue[i], 2);
        if (size_t(s.code) < atlas.map.neighbours.size())
            for (int n : atlas.map.neighbours[size_t(s.code)])
                nb += (nb.empty() ? "" : " ") + std::to_string(n);
        std::string enc = "-", pred = "-";
        if (atlas.hasUsage) {
            enc = fixed(100.0 * u.encoded[size_t(s.code)] / std::max<int64_t>(u.encodedWindows, 1),
                        2) +
                  "%";
            pred = fixed(100.0 * u.predicted[size_t(s.code)] /
                             std::max<int64_t>(u.predictedWindows, 1),
                         2) +
                   "%";
        }
        md << "| " << s.code << " | " << s.label << " | " << fixed(s.jawMean) << " | "
           << fixed(s.jawRange) << " | " << fixed(s.lipMean) << " | " << fixed(s.lipDelta) << " | "
           << fixed(s.pitchRange) << " | " << fixed(s.pitchSpeed, 2) << " | " << fixed(s.yawRange)
           << " | " << dom << " | " << fixed(s.roundTrip, 2) << " | " << enc << " | " << pred
           << " | " << nb << " |\n";
    }
    if (atlas.hasUsage) {
        md << "\n## Speaker contexts\n\nFor the most used codes: the dataset windows where the "
              "predictor gives the code the highest probability (energy = mean speaker mel "
              "feature over the window; pause = energy in the split's lowest quarter; speaker "
              "pitch/jaw range over the window and the 4 before it, rad).\n\n";
        std::vector<int> order(static_cast<size_t>(atlas.codes));
        for (int c = 0; c < atlas.codes; ++c)
            order[size_t(c)] = c;
        std::stable_sort(order.begin(), order.end(),
                         [&](int a, int b) { return u.encoded[size_t(a)] > u.encoded[size_t(b)]; });
        order.resize(std::min<size_t>(order.size(), 12));
        for (int c : order) {
            md << "### Code " << c << " (" << atlas.summaries[size_t(c)].label << ")\n\n";
            md << "| sequence | window | p | ground truth | energy | pause | speaker pitch range "
                  "| speaker jaw range |\n|---:|---:|---:|---:|---:|---|---:|---:|\n";
            for (const SpeakerContext& x : atlas.contexts[size_t(c)])
                md << "| " << x.sequence << " | " << x.window << " | " << fixed(x.probability)
                   << " | " << x.groundTruth << " | " << fixed(x.audioEnergy, 2) << " | "
                   << (x.pause ? "yes" : "no") << " | " << fixed(x.speakerPitchRange) << " | "
                   << fixed(x.speakerJawRange) << " |\n";
            md << "\n";
        }
    }
    LS_TRY(writeFileAtomic(path("report.md"), md.str()));
    files.written.push_back(path("report.md"));

    Json j = Json::object();
    j["model"] = atlas.modelId;
    j["codes"] = atlas.codes;
    j["roundTripRate"] = roundTripRate(atlas.summaries);
    Json codes = Json::array();
    for (const CodeSummary& s : atlas.summaries) {
        Json c = {{"code", s.code},
                  {"label", s.label},
                  {"jawMean", s.jawMean},
                  {"jawRange", s.jawRange},
                  {"lipMean", s.lipMean},
                  {"lipRange", s.lipRange},
                  {"lipDelta", s.lipDelta},
                  {"pitchMean", s.pitchMean},
                  {"pitchRange", s.pitchRange},
                  {"pitchSpeed", s.pitchSpeed},
                  {"yawRange", s.yawRange},
                  {"expressionEnergy", s.expressionEnergy},
                  {"dominant", s.dominant},
                  {"dominantValue", s.dominantValue},
                  {"roundTrip", s.roundTrip}};
        if (size_t(s.code) < size_t(atlas.map.coordinates.rows()))
            c["map"] = {atlas.map.coordinates(s.code, 0), atlas.map.coordinates(s.code, 1)};
        if (size_t(s.code) < atlas.map.neighbours.size())
            c["neighbours"] = atlas.map.neighbours[size_t(s.code)];
        if (atlas.hasUsage) {
            c["encoded"] = u.encoded[size_t(s.code)];
            c["predicted"] = u.predicted[size_t(s.code)];
            c["meanProbability"] = u.meanProbability[size_t(s.code)];
        }
        codes.push_back(c);
    }
    j["codeTable"] = codes;
    if (atlas.hasUsage)
        j["usage"] = {{"data", atlas.dataSplit},
                      {"encodedWindows", u.encodedWindows},
                      {"predictedWindows", u.predictedWindows},
                      {"encodedPerplexity", u.encodedPerplexity},
                      {"predictedPerplexity", u.predictedPerplexity},
                      {"dead", u.dead},
                      {"rare", u.rare}};
    if (atlas.hasRoundTrip) {
        Json channels = Json::array();
        for (const ChannelRoundTrip& c : atlas.roundTrip.channels)
            channels.push_back({{"channel", c.channel},
                                {"name", motionChannelName(c.channel)},
                                {"inputStd", c.inputStd},
                                {"decodedStd", c.decodedStd},
                                {"correlation", c.correlation},
                                {"meanAbsError", c.meanAbsError}});
        j["vqRoundTrip"] = {{"sequences", atlas.roundTrip.sequences},
                            {"framesPerSequence", atlas.roundTrip.framesPerSequence},
                            {"channels", channels}};
    }
    LS_TRY(writeJsonFile(path("atlas.json"), j));
    files.written.push_back(path("atlas.json"));
    return files;
}

}  // namespace ls
