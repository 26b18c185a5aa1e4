#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "app/cli/commands.h"
#include "core/audio/audiobuffer.h"
#include "core/base/json.h"
#include "core/base/npz.h"
#include "core/media/mediainfo.h"
#include "core/model/modelbundle.h"
#include "core/motion/flamejson.h"
#include "core/motion/l2ldataset.h"

namespace fs = std::filesystem;

namespace ls::cli {

namespace {

std::string fmt(double v, int precision = 4) {
    std::ostringstream s;
    s.precision(precision);
    s << v;
    return s.str();
}

std::string describeArray(const NpyArray& a) {
    std::string out = std::string(dtypeName(a.dtype)) + " " + a.shapeString();
    if (a.dtype == DType::Unicode) {
        out += " <U" + std::to_string(a.unicodeChars) + ">";
        if (!a.strings.empty()) {
            out += ", first: ";
            for (size_t i = 0; i < std::min<size_t>(3, a.strings.size()); ++i)
                out += (i ? ", \"" : "\"") + a.strings[i] + "\"";
        }
        return out;
    }
    const auto values = a.toDoubles();
    if (!values.ok() || values->empty())
        return out;
    double lo = INFINITY, hi = -INFINITY, sum = 0;
    size_t nonFinite = 0;
    for (double v : *values) {
        if (!std::isfinite(v)) {
            ++nonFinite;
            continue;
        }
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        sum += v;
    }
    const size_t finite = values->size() - nonFinite;
    if (finite)
        out += ", min " + fmt(lo) + ", max " + fmt(hi) + ", mean " + fmt(sum / double(finite));
    if (nonFinite)
        out += ", " + std::to_string(nonFinite) + " non-finite values";
    return out;
}

Result<std::string> describeNpy(const std::string& path) {
    LS_ASSIGN_OR_RETURN(NpyArray a, readNpy(path));
    std::string out = path + ": npy array, " + describeArray(a) + "\n";
    if (a.isNumeric() && a.shape.size() == 3 && a.shape[1] == size_t(kL2LFrames) &&
        (a.shape[2] == size_t(kDecaDims) || a.shape[2] == size_t(kMotionDims)))
        out += "  looks like L2L faces: " + std::to_string(a.shape[0]) +
               " sequences of 64 frames (2.13 s at 30 fps); columns [exp 0:50 | rot 50:53 | jaw "
               "53:56]\n";
    if (a.isNumeric() && a.shape.size() == 3 && a.shape[1] == size_t(4 * kL2LFrames) &&
        a.shape[2] == size_t(kMelBins))
        out += "  looks like L2L audio features: " + std::to_string(a.shape[0]) +
               " sequences of 256 mel frames x 128 bins (120 Hz)\n";
    if (a.isNumeric() && a.shape.size() == 2 && a.shape[1] == size_t(kMotionDims))
        out += "  looks like a motion sequence: " + std::to_string(a.shape[0]) + " frames (" +
               fmt(double(a.shape[0]) / kDefaultFps) + " s at 30 fps)\n";
    return out;
}

Result<std::string> describeNpz(const std::string& path) {
    LS_ASSIGN_OR_RETURN(NpzArchive archive, readNpz(path));
    std::string out = path + ": npz archive, " + std::to_string(archive.size()) + " arrays\n";
    for (const auto& [name, a] : archive)
        out += "  " + name + ": " + describeArray(a) + "\n";
    return out;
}

Result<std::string> describeJson(const std::string& path) {
    LS_ASSIGN_OR_RETURN(Json doc, readJsonFile(path));
    const std::string format =
        doc.is_object() && doc.contains("format") && doc["format"].is_string()
            ? doc["format"].get<std::string>()
            : "";
    if (doc.is_object() &&
        (format == "listener-studio/flame-sequence" || doc.contains("expression"))) {
        LS_ASSIGN_OR_RETURN(FlameSequence seq, readFlameJson(path));
        std::string out = path + ": FLAME sequence JSON v1, " +
                          std::to_string(seq.motion.frames()) + " frames at " +
                          fmt(seq.motion.fps()) + " fps (" + fmt(seq.motion.durationSeconds()) +
                          " s)\n";
        out += "  provenance: " + seq.provenanceJson + "\n";
        if (seq.motion.frames() > 0) {
            const auto pitch = seq.motion.pitchSeries();
            const auto [lo, hi] = std::minmax_element(pitch.begin(), pitch.end());
            out += "  head pitch range " + fmt(*lo) + " .. " + fmt(*hi) + " rad\n";
        }
        return out;
    }
    std::string out = path + ": JSON " + jsonTypeName(doc);
    if (!format.empty())
        out += ", format \"" + format + "\"";
    if (doc.is_object()) {
        out += ", keys:";
        for (auto it = doc.begin(); it != doc.end(); ++it)
            out += " " + it.key();
    } else if (doc.is_array()) {
        out += " of " + std::to_string(doc.size()) + " items";
    }
    return out + "\n";
}

Result<std::string> describeBundle(const std::string& path) {
    LS_ASSIGN_OR_RETURN(std::shared_ptr<ModelBundle> b, ModelBundle::load(path));
    const ModelConfig& c = b->config();
    std::string out = path + ": model bundle " + b->id() + ", config '" + c.name +
                      "', speaker input " + speakerInputName(c.predictor.speakerInput) +
                      (c.predictor.noVq ? " (NoVQ)" : "") + "\n";
    out += "  VQ-VAE " + fmt(b->vqParameterCount() / 1e6, 3) + " M parameters, " +
           std::to_string(c.vq.codebookSize) + " codes" +
           (c.vq.faceCodes > 0 ? " (" + std::to_string(c.vq.codebookSize / c.vq.faceCodes) +
                                     " head x " + std::to_string(c.vq.faceCodes) + " face)"
                               : std::string()) +
           " of " + std::to_string(c.vq.codeDim) + "; predictor " +
           fmt(b->predictorParameterCount() / 1e6, 3) + " M parameters\n";
    out += "  sampling: temperature " + fmt(c.sampling.temperature) + ", top-p " +
           fmt(c.sampling.topP) +
           (c.sampling.guidance != 1.0 ? ", guidance " + fmt(c.sampling.guidance) : "") +
           (c.vq.faceCodes > 0 && c.faceTemperatureScale != 1.0
                ? ", face codes at " + fmt(c.faceTemperatureScale) + "x the temperature"
                : std::string()) +
           (c.vq.faceCodes > 0 && c.faceGuidanceScale != 1.0 && c.sampling.guidance != 1.0
                ? ", face guidance " + fmt(c.faceGuidance(c.sampling.guidance))
                : std::string()) +
           (c.clipEdges == ClipEdges::Mean ? ", mean clip edges (no past)" : "") + "\n";
    out += "  provenance: " + b->provenance().dump() + "\n";
    const Json& training = b->trainingState();
    if (stringOr(training, "stage", "done") != "done")
        out += "  checkpoint: stage " + stringOr(training, "stage", "") + ", step " +
               std::to_string(integerOr(training, "step", 0)) +
               " (continue with listener-cli train --resume)\n";
    return out;
}

Result<std::string> describeMedia(const std::string& path) {
    LS_ASSIGN_OR_RETURN(MediaInfo info, probeMedia(path));
    std::string out =
        path + ": media (" + info.container + "), " + fmt(info.durationSeconds) + " s\n";
    if (info.hasVideo)
        out += "  video: " + info.videoCodec + " " + std::to_string(info.width) + "x" +
               std::to_string(info.height) + " at " + fmt(info.videoFps) + " fps, ~" +
               std::to_string(info.videoFrameCount) + " frames\n";
    else
        out += "  video: none\n";
    if (info.hasAudio)
        out += "  audio: " + info.audioCodec + " " + std::to_string(info.audioSampleRate) +
               " Hz, " + std::to_string(info.audioChannels) + " channel(s)\n";
    else
        out +=
            "  audio: none (the studio needs speaker audio: add an audio track or pick another "
            "file)\n";
    return out;
}

Result<std::string> describeSplit(const std::string& dir, const std::string& split) {
    L2LReadOptions options;
    options.readAudio = false;
    LS_ASSIGN_OR_RETURN(L2LSplit s, readL2LSplit(dir, split, options));
    const auto audio = readNpy(
        (fs::path(dir) / split /
         ("p" + std::to_string(1 - defaultListenerSide(dir)) + "_speak_audio_clean_deca.npy"))
            .string());
    std::string out = "  " + split + ": " + std::to_string(s.count) + " sequences x " +
                      std::to_string(s.frames) + " frames of listener motion with speaker motion";
    if (audio.ok())
        out += ", audio " + audio->shapeString();
    else
        return audio.error();
    out += s.files.empty() ? ", no files array\n" : ", files array present\n";
    return out;
}

Result<std::string> describeFolder(const std::string& dir) {
    std::string out;
    if (isL2LChannelFolder(dir)) {
        const int side = defaultListenerSide(dir);
        out += dir + ": L2L dataset folder (listener p" + std::to_string(side) + ", speaker p" +
               std::to_string(1 - side) + ")\n";
        for (const char* split : {"train", "test"}) {
            if (!fs::is_directory(fs::path(dir) / split)) {
                out += std::string("  ") + split + ": missing\n";
                continue;
            }
            LS_ASSIGN_OR_RETURN(std::string line, describeSplit(dir, split));
            out += line;
        }
    } else {
        int channels = 0;
        std::vector<fs::path> entries;
        for (const auto& e : fs::directory_iterator(dir))
            entries.push_back(e.path());
        std::sort(entries.begin(), entries.end());
        for (const auto& p : entries)
            if (fs::is_directory(p) && isL2LChannelFolder(p.string())) {
                if (!channels++)
                    out += dir + ": folder of L2L channels\n";
                LS_ASSIGN_OR_RETURN(std::string sub, describeFolder(p.string()));
                out += sub;
            }
        if (!channels) {
            out += dir + ": folder with " + std::to_string(entries.size()) +
                   " entries (not an L2L dataset)\n";
            return out;
        }
    }
    // A synthetic corpus also carries its config, event log and raw conversations.
    const fs::path config = fs::path(dir) / "synth_config.json";
    if (fs::exists(config)) {
        LS_ASSIGN_OR_RETURN(Json doc, readJsonFile(config.string()));
        out += "  synthetic corpus: synth_config.json";
        if (doc.contains("seed"))
            out += ", seed " + doc["seed"].dump();
        out += "\n";
    }
    const fs::path events = fs::path(dir) / "events.json";
    if (fs::exists(events)) {
        LS_ASSIGN_OR_RETURN(Json doc, readJsonFile(events.string()));
        size_t count = 0;
        if (doc.contains("conversations") && doc["conversations"].is_array())
            for (const Json& c : doc["conversations"])
                if (c.contains("events") && c["events"].is_array())
                    count += c["events"].size();
        out += "  planted event log: events.json (" + std::to_string(count) + " events)\n";
    }
    const fs::path conversations = fs::path(dir) / "conversations";
    if (fs::is_directory(conversations)) {
        int n = 0;
        for (const auto& e : fs::recursive_directory_iterator(conversations))
            n += e.is_regular_file() && e.path().filename() == "speaker.wav";
        out += "  raw conversations: " + std::to_string(n) +
               " (speaker.wav, speaker/listener motion as npy + FLAME JSON, events.json)\n";
    }
    return out;
}

Result<std::string> describe(const std::string& path) {
    std::error_code ec;
    if (!fs::exists(path, ec))
        return makeError(ErrorCode::NotFound, path + ": no such file or folder");
    if (fs::is_directory(path, ec))
        return describeFolder(path);
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == ".npy")
        return describeNpy(path);
    if (ext == ".npz")
        return describeNpz(path);
    if (ext == ".lsm" || ext == ".ckpt")
        return describeBundle(path);
    if (ext == ".json")
        return describeJson(path);
    if (ext == ".wav") {
        // Our own reader first: it is strict and says exactly what is wrong with a WAV file.
        LS_ASSIGN_OR_RETURN(AudioBuffer audio, readWav(path));
        LS_ASSIGN_OR_RETURN(std::string media, describeMedia(path));
        return media + "  decoded: " + std::to_string(audio.samples.size()) + " mono samples at " +
               std::to_string(audio.sampleRate) + " Hz\n";
    }
    return describeMedia(path);
}

}  // namespace

void addInfoCommand(CLI::App& app, int& exitCode) {
    auto paths = std::make_shared<std::vector<std::string>>();
    CLI::App* cmd = app.add_subcommand(
        "info",
        "Describe any file the project reads: .npy, .npz, an L2L dataset folder, FLAME JSON, a "
        "synth corpus, or a media file (mp4, mkv, webm, wav, mp3, flac, ...)");
    cmd->add_option("paths", *paths, "Files or folders to describe")->required();
    cmd->callback([paths, &exitCode]() {
        for (const std::string& p : *paths) {
            auto text = describe(p);
            if (text.ok()) {
                std::fputs(text->c_str(), stdout);
            } else {
                std::fprintf(stderr, "listener-cli info: %s\n", text.error().message.c_str());
                exitCode = 1;
            }
        }
    });
}

}  // namespace ls::cli
