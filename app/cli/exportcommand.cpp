// listener-cli export: a listener motion file (FLAME JSON or .npy) into the formats animators'
// tools read: glTF 2.0 (.glb / .gltf) and the ARKit / Live Link Face CSV (core/interchange).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/cli/commands.h"
#include "app/cli/faceoption.h"
#include "core/base/fileio.h"
#include "core/interchange/arkitcsv.h"
#include "core/interchange/gltfexport.h"
#include "core/motion/flamejson.h"

namespace fs = std::filesystem;

namespace ls::cli {

namespace {

struct ExportOptions {
    std::string motion, face = "proxy", format, out;
    double fps = 0;
};

int fail(const std::string& message) {
    std::fprintf(stderr, "listener-cli export: %s\n", message.c_str());
    return 1;
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

// --format, or the output's extension when it is not given.
std::string formatFor(const ExportOptions& o) {
    if (!o.format.empty())
        return o.format;
    const std::string ext = lower(fs::path(o.out).extension().string());
    if (ext == ".gltf")
        return "gltf";
    if (ext == ".csv")
        return "arkit-csv";
    return "glb";
}

int runExport(const ExportOptions& o) {
    const std::string format = formatFor(o);
    MotionSequence motion;
    std::string provenance;
    if (lower(fs::path(o.motion).extension().string()) == ".json") {
        auto seq = readFlameJson(o.motion);
        if (!seq.ok())
            return fail(seq.error().message);
        motion = std::move(seq->motion);
        provenance = seq->provenanceJson;
    } else {
        auto read = readMotionFile(o.motion);
        if (!read.ok())
            return fail(read.error().message);
        motion = std::move(*read);
    }
    if (motion.empty())
        return fail(o.motion + ": no motion frames");
    if (auto finite = motion.checkFinite(o.motion); !finite.ok())
        return fail(finite.error().message);
    if (o.fps > 0)
        motion = motion.resampled(o.fps);
    auto face = loadFaceOption(o.face);
    if (!face.ok())
        return fail(face.error().message);

    if (format == "arkit-csv") {
        auto mapping = arkitMappingFor(**face);
        if (!mapping.ok())
            return fail(mapping.error().message);
        auto text = toLiveLinkCsv(motion, *mapping, o.out);
        if (!text.ok())
            return fail(text.error().message);
        if (auto s = writeFileAtomic(o.out, *text); !s.ok())
            return fail(s.error().message);
        std::printf("wrote %s: Live Link Face CSV, %d frames at %g fps, 52 ARKit blendshapes\n",
                    o.out.c_str(), motion.frames(), motion.fps());
        if (mapping->fitted)
            std::printf(
                "the ARKit mapping of %s is fitted on its landmarks: it explains %.0f%% "
                "of their motion\n",
                mapping->face.c_str(), 100.0 * mapping->landmarkR2);
        return 0;
    }
    GltfExportOptions options;
    options.provenanceJson = provenance == "{}" ? std::string() : provenance;
    GltfExportSummary summary;
    auto bytes = gltfBytes(motion, **face, format == "glb", o.out, options, &summary);
    if (!bytes.ok())
        return fail(bytes.error().message);
    if (auto s = writeFileAtomic(o.out, *bytes); !s.ok())
        return fail(s.error().message);
    std::printf("wrote %s: %s, %d frames at %g fps, %d morph targets, %d joints, %.1f MB%s\n",
                o.out.c_str(), format == "glb" ? "binary glTF" : "glTF", summary.frames,
                motion.fps(), summary.morphTargets, summary.joints, double(summary.bytes) / 1e6,
                summary.exactSkin ? "" : " (the skeleton approximates the face's rig)");
    return 0;
}

}  // namespace

void addExportCommand(CLI::App& app, int& exitCode) {
    auto o = std::make_shared<ExportOptions>();
    CLI::App* cmd = app.add_subcommand(
        "export",
        "Export listener motion for animators' tools: glTF 2.0 with morph targets and a "
        "skeleton (.glb, .gltf), or an ARKit / Live Link Face CSV take");
    cmd->add_option("--motion", o->motion, "Listener motion: FLAME .json or .npy (frames x 56)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--format", o->format,
                    "glb, gltf or arkit-csv (default: from the output's extension; glb)")
        ->check(CLI::IsMember({"glb", "gltf", "arkit-csv"}));
    cmd->add_option("--face", o->face, "Face model: 'proxy' (built in) or a FLAME .npz")
        ->capture_default_str();
    cmd->add_option("--fps", o->fps, "Frame rate of the export (default: the motion's)")
        ->check(CLI::Range(1.0, 240.0));
    cmd->add_option("-o,--out", o->out, "Output file")->required();
    cmd->callback([o, &exitCode]() { exitCode = runExport(*o); });
}

}  // namespace ls::cli
