#include "core/motion/flamejson.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "core/base/fileio.h"
#include "core/base/json.h"
#include "core/base/npyarray.h"

namespace ls {

namespace {

constexpr const char* kFormatName = "listener-studio/flame-sequence";

// Shortest text that reads back as exactly `v`, even when the reader parses into a double and
// then rounds to float (as nlohmann + our import do).
void appendFloat(std::string& out, float v) {
    if (!std::isfinite(v)) {
        out += "null";
        return;
    }
    char buf[64];
    char* end = std::to_chars(buf, buf + sizeof(buf) - 1, v).ptr;
    *end = '\0';
    if (float(std::strtod(buf, nullptr)) != v) {
        end = std::to_chars(buf, buf + sizeof(buf) - 1, double(v)).ptr;
        *end = '\0';
    }
    out.append(buf, end);
}

void appendMatrix(std::string& out, const char* key, const MotionMatrix& m, int offset, int cols) {
    out += "  \"";
    out += key;
    out += "\": [";
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
        out += r ? ",\n    [" : "\n    [";
        for (int c = 0; c < cols; ++c) {
            if (c)
                out += ", ";
            appendFloat(out, m(r, offset + c));
        }
        out += "]";
    }
    out += m.rows() ? "\n  ]" : "]";
}

}  // namespace

std::string toFlameJson(const FlameSequence& sequence) {
    const MotionMatrix& m = sequence.motion.data();
    Json provenance = Json::object();
    if (auto parsed = parseJson(sequence.provenanceJson, "provenance");
        parsed.ok() && parsed->is_object())
        provenance = *parsed;
    std::string out = "{\n";
    out += "  \"format\": \"" + std::string(kFormatName) + "\",\n";
    out += "  \"version\": " + std::to_string(kFlameJsonVersion) + ",\n";
    out += "  \"fps\": " + Json(sequence.motion.fps()).dump() + ",\n";
    out += "  \"frames\": " + std::to_string(m.rows()) + ",\n";
    out += "  \"provenance\": " + provenance.dump() + ",\n";
    appendMatrix(out, "expression", m, 0, kExpressionDims);
    out += ",\n";
    appendMatrix(out, "jaw_pose", m, kJawOffset, 3);
    out += ",\n";
    appendMatrix(out, "global_orient", m, kRotationOffset, 3);
    out += "\n}\n";
    return out;
}

Status writeFlameJson(const std::string& path, const FlameSequence& sequence) {
    LS_TRY(sequence.motion.checkFinite(path));
    return writeFileAtomic(path, toFlameJson(sequence));
}

Result<FlameSequence> parseFlameJson(const std::string& text, const std::string& name) {
    LS_ASSIGN_OR_RETURN(Json doc, parseJson(text, name));
    if (!doc.is_object())
        return makeError(ErrorCode::Format,
                         name + ": expected a JSON object, found " + jsonTypeName(doc));
    if (auto format = doc.find("format");
        format != doc.end() && (!format->is_string() || *format != kFormatName))
        return makeError(ErrorCode::Format, name + ": field 'format': expected \"" +
                                                std::string(kFormatName) + "\", found " +
                                                format->dump());
    LS_ASSIGN_OR_RETURN(double version, requireNumber(doc, "version", name));
    if (version != kFlameJsonVersion)
        return makeError(ErrorCode::Unsupported, name + ": field 'version': expected 1, found " +
                                                     Json(version).dump() +
                                                     " (written by a newer tool?)");
    LS_ASSIGN_OR_RETURN(double fps, requireNumber(doc, "fps", name));
    if (!(fps > 0 && fps <= 1000))
        return makeError(
            ErrorCode::Value,
            name + ": field 'fps': expected a rate in (0, 1000], found " + Json(fps).dump());
    LS_ASSIGN_OR_RETURN(double framesValue, requireNumber(doc, "frames", name));
    if (framesValue < 0 || framesValue != std::floor(framesValue) || framesValue > 1e8)
        return makeError(ErrorCode::Value,
                         name + ": field 'frames': expected a non-negative integer, found " +
                             Json(framesValue).dump());
    const size_t frames = size_t(framesValue);

    struct Group {
        const char* key;
        int offset, cols;
    };
    const Group groups[] = {{"expression", 0, kExpressionDims},
                            {"jaw_pose", kJawOffset, 3},
                            {"global_orient", kRotationOffset, 3}};
    // Every group is read and checked before the motion is allocated: 'frames' alone does not
    // size memory (a file claiming 10^8 frames with no rows is an error, not a 22 GB allocation).
    std::vector<float> values[3];
    for (int k = 0; k < 3; ++k) {
        const Group& g = groups[k];
        size_t rows = 0;
        LS_ASSIGN_OR_RETURN(values[k], requireMatrix(doc, g.key, size_t(g.cols), name, &rows));
        if (rows != frames)
            return makeError(ErrorCode::Mismatch,
                             name + ": field '" + g.key + "': expected " + std::to_string(frames) +
                                 " rows ('frames'), found " + std::to_string(rows));
    }
    MotionSequence motion(int(frames), fps);
    for (int k = 0; k < 3; ++k)
        for (size_t r = 0; r < frames; ++r)
            for (int c = 0; c < groups[k].cols; ++c)
                motion.data()(Eigen::Index(r), groups[k].offset + c) =
                    values[k][r * size_t(groups[k].cols) + size_t(c)];
    FlameSequence seq;
    seq.motion = std::move(motion);
    if (auto p = doc.find("provenance"); p != doc.end()) {
        if (!p->is_object())
            return makeError(
                ErrorCode::Format,
                name + ": field 'provenance': expected object, found " + jsonTypeName(*p));
        seq.provenanceJson = p->dump();
    }
    return seq;
}

Result<FlameSequence> readFlameJson(const std::string& path) {
    LS_ASSIGN_OR_RETURN(std::string text, readFileText(path));
    return parseFlameJson(text, path);
}

Result<MotionSequence> readMotionFile(const std::string& path, double fps) {
    const std::string ext = std::filesystem::path(path).extension().string();
    if (ext == ".json") {
        LS_ASSIGN_OR_RETURN(FlameSequence seq, readFlameJson(path));
        return std::move(seq.motion);
    }
    if (ext != ".npy")
        return makeError(
            ErrorCode::Unsupported,
            path + ": expected a motion file (.npy or FLAME .json), found '" + ext + "'");
    LS_ASSIGN_OR_RETURN(NpyArray a, readNpy(path));
    std::vector<size_t> shape = a.shape;
    if (shape.size() == 3 && shape[0] == 1)
        shape.erase(shape.begin());
    if (!a.isNumeric() || shape.size() != 2 ||
        (shape[1] != size_t(kMotionDims) && shape[1] != size_t(kDecaDims)))
        return makeError(
            ErrorCode::Shape,
            path + ": expected a float array of shape (frames, 56) or (frames, 184), found " +
                std::string(dtypeName(a.dtype)) + " " + a.shapeString());
    LS_ASSIGN_OR_RETURN(std::vector<float> values, a.toFloats());
    MotionSequence motion(int(shape[0]), fps);
    for (size_t r = 0; r < shape[0]; ++r)
        for (int c = 0; c < kMotionDims; ++c)
            motion.data()(Eigen::Index(r), c) = values[r * shape[1] + size_t(c)];
    LS_TRY(motion.checkFinite(path));
    return motion;
}

Result<MotionSequence> readMotionTrack(const std::string& path, const std::string& what,
                                       int frames) {
    LS_ASSIGN_OR_RETURN(MotionSequence read, readMotionFile(path));
    return fitMotionTrack(read, path, what, frames);
}

Result<MotionSequence> fitMotionTrack(const MotionSequence& read, const std::string& path,
                                      const std::string& what, int frames) {
    LS_TRY(read.checkFinite(path));
    MotionSequence motion = read.resampled(kDefaultFps);
    const double audioSeconds = frames / kDefaultFps;
    if (std::abs(motion.durationSeconds() - audioSeconds) > 1.0) {
        char text[160];
        std::snprintf(text, sizeof text,
                      " track is %.2f s (%d frames at %g fps) but the audio is %.2f s; they must "
                      "agree within one second",
                      read.durationSeconds(), read.frames(), read.fps(), audioSeconds);
        return makeError(ErrorCode::Mismatch, path + ": the " + what + text);
    }
    return motion;
}

}  // namespace ls
