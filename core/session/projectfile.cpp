// The project file format: JSON text <-> Project, with no Session (the fuzzer builds it alone).
#include "core/session/project.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "core/base/fileio.h"
#include "core/base/json.h"
#include "core/session/trackjson.h"

namespace fs = std::filesystem;

namespace ls {

namespace {

const char* originName(TokenOrigin origin) {
    switch (origin) {
        case TokenOrigin::Sampled:
            return "sampled";
        case TokenOrigin::Take:
            return "take";
        case TokenOrigin::Manual:
            return "manual";
    }
    return "sampled";
}

std::string storedPath(const std::string& path, const std::string& baseDir) {
    if (path.empty() || baseDir.empty())
        return path;
    // Lexical on both sides, as resolvedPath reads it back: resolving symlinks here would
    // store a path that reads back as another one.
    std::error_code ec;
    const fs::path abs = fs::absolute(path, ec).lexically_normal();
    const fs::path base = fs::absolute(baseDir, ec).lexically_normal();
    const fs::path rel = abs.lexically_relative(base);
    // Relative when it stays within two levels above the project (a sibling tree), so moving
    // a project folder keeps working.
    if (rel.empty())
        return abs.string();
    int ups = 0;
    for (const auto& part : rel)
        if (part == "..")
            ++ups;
    return ups <= 2 ? rel.generic_string() : abs.string();
}

// Absolute paths are normalised too ("//a/./b" is "/a/b"), as storedPath writes them, so a
// path read from a project survives saving it again. A path of slashes alone is the root:
// lexically_normal keeps "//////" as it is, which saves as "../.." and reads back as "/".
std::string resolvedPath(const std::string& path, const std::string& baseDir) {
    if (path.empty())
        return path;
    if (path.find_first_not_of('/') == std::string::npos)
        return "/";
    if (fs::path(path).is_absolute())
        return fs::path(path).lexically_normal().string();
    if (baseDir.empty())
        return path;
    return (fs::path(baseDir) / path).lexically_normal().string();
}

std::string seedHex(uint64_t seed) {
    char buf[20];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(seed));
    return buf;
}

Result<uint64_t> parseSeedHex(const Json& j, const std::string& where) {
    if (!j.is_string() || j.get<std::string>().size() != 16)
        return makeError(ErrorCode::Format, where + ": expected a 16-digit hex string");
    const std::string s = j.get<std::string>();
    uint64_t v = 0;
    for (char c : s) {
        int d = (c >= '0' && c <= '9') ? c - '0' : (c >= 'a' && c <= 'f') ? c - 'a' + 10 : -1;
        if (d < 0)
            return makeError(ErrorCode::Format, where + ": '" + s + "' is not hex");
        v = v * 16 + uint64_t(d);
    }
    return v;
}

Result<std::string> optionalString(const Json& obj, const char* key, const std::string& where) {
    if (!obj.contains(key) || obj[key].is_null())
        return std::string();
    if (!obj[key].is_string())
        return makeError(ErrorCode::Format, where + "." + key + ": expected a string");
    return obj[key].get<std::string>();
}

}  // namespace

std::string projectToJson(const Project& project, const std::string& baseDir) {
    Json windows = Json::array();
    for (const TokenEntry& e : project.track.tokens)
        windows.push_back({{"code", e.code},
                           {"p", e.probability},
                           {"pinned", e.pinned},
                           {"seed", seedHex(e.seed)},
                           {"origin", originName(e.origin)}});
    Json sampling = Json::array();
    const auto& s = project.track.sampling;
    for (size_t k = 0; k < s.size();) {
        size_t end = k + 1;
        while (end < s.size() && s[end] == s[k])
            ++end;
        Json range = {{"begin", k},
                      {"end", end},
                      {"temperature", s[k].temperature},
                      {"top_p", s[k].topP},
                      {"guidance", s[k].guidance}};
        if (s[k].steered()) {
            Json steer = Json::object();
            for (int i = 0; i < kIntents; ++i)
                if (s[k].steer[size_t(i)] != 0.0)
                    steer[kIntentNames[i]] = s[k].steer[size_t(i)];
            range["steer"] = steer;
        }
        sampling.push_back(range);
        k = end;
    }
    Json j = {
        {"format", kProjectFormat},
        {"version", kProjectVersion},
        {"clip",
         {{"audio", storedPath(project.clip.audio, baseDir)},
          {"video", storedPath(project.clip.video, baseDir)},
          {"speaker_motion", storedPath(project.clip.speakerMotion, baseDir)},
          {"ground_truth", storedPath(project.clip.groundTruth, baseDir)}}},
        {"model", {{"path", storedPath(project.modelPath, baseDir)}, {"id", project.modelId}}},
        {"face", project.face == "proxy" ? project.face : storedPath(project.face, baseDir)},
        {"seed", seedHex(project.seed)},
        {"windows", windows},
        {"sampling", sampling}};
    if (!project.track.adjustments.empty())
        j["adjustments"] = adjustmentsJson(project.track.adjustments);
    return j.dump(1) + "\n";
}

Status writeProject(const std::string& path, const Project& project) {
    const std::string baseDir = fs::absolute(path).parent_path().string();
    return writeFileAtomic(path, projectToJson(project, baseDir));
}

Result<Project> parseProject(const std::string& text, const std::string& name,
                             const std::string& baseDir) {
    LS_ASSIGN_OR_RETURN(Json j, parseJson(text, name));
    if (!j.is_object() || stringOr(j, "format", "") != kProjectFormat)
        return makeError(ErrorCode::Format,
                         name + ": not a Listener Studio project (format is not \"" +
                             std::string(kProjectFormat) + "\")");
    if (!j.contains("version") || !j["version"].is_number_integer())
        return makeError(ErrorCode::Format, name + ": version: expected an integer");
    if (j["version"].get<int>() != kProjectVersion)
        return makeError(ErrorCode::Unsupported, name + ": project version " +
                                                     std::to_string(j["version"].get<int>()) +
                                                     " (this studio reads version " +
                                                     std::to_string(kProjectVersion) + ")");
    Project p;
    if (!j.contains("clip") || !j["clip"].is_object())
        return makeError(ErrorCode::NotFound, name + ": clip: missing");
    const Json& clip = j["clip"];
    const std::string where = name + ": clip";
    LS_ASSIGN_OR_RETURN(std::string audio, optionalString(clip, "audio", where));
    LS_ASSIGN_OR_RETURN(std::string video, optionalString(clip, "video", where));
    LS_ASSIGN_OR_RETURN(std::string speaker, optionalString(clip, "speaker_motion", where));
    LS_ASSIGN_OR_RETURN(std::string truth, optionalString(clip, "ground_truth", where));
    if (audio.empty() && video.empty())
        return makeError(ErrorCode::NotFound, name + ": clip: needs an audio or a video file");
    p.clip = {resolvedPath(audio, baseDir), resolvedPath(video, baseDir),
              resolvedPath(speaker, baseDir), resolvedPath(truth, baseDir)};
    if (!j.contains("model") || !j["model"].is_object())
        return makeError(ErrorCode::NotFound, name + ": model: missing");
    LS_ASSIGN_OR_RETURN(std::string modelPath,
                        optionalString(j["model"], "path", name + ": model"));
    LS_ASSIGN_OR_RETURN(p.modelId, optionalString(j["model"], "id", name + ": model"));
    if (modelPath.empty())
        return makeError(ErrorCode::NotFound, name + ": model.path: missing");
    p.modelPath = resolvedPath(modelPath, baseDir);
    LS_ASSIGN_OR_RETURN(std::string face, optionalString(j, "face", name));
    p.face = face.empty() || face == "proxy" ? "proxy" : resolvedPath(face, baseDir);
    LS_ASSIGN_OR_RETURN(p.seed, parseSeedHex(j.value("seed", Json()), name + ": seed"));
    if (!j.contains("windows") || !j["windows"].is_array())
        return makeError(ErrorCode::NotFound, name + ": windows: expected an array");
    const Json& windows = j["windows"];
    for (size_t k = 0; k < windows.size(); ++k) {
        const Json& w = windows[k];
        const std::string at = name + ": windows[" + std::to_string(k) + "]";
        if (!w.is_object() || !w.contains("code") || !w["code"].is_number_integer() ||
            !w.contains("p") || !w["p"].is_number() || !w.contains("pinned") ||
            !w["pinned"].is_boolean())
            return makeError(ErrorCode::Format,
                             at + ": expected {code: int, p: number, pinned: bool, seed, origin}");
        TokenEntry e;
        e.code = w["code"].get<int>();
        e.probability = w["p"].get<float>();
        e.pinned = w["pinned"].get<bool>();
        LS_ASSIGN_OR_RETURN(e.seed, parseSeedHex(w.value("seed", Json()), at + ".seed"));
        const Json originValue = w.value("origin", Json("sampled"));
        if (!originValue.is_string())
            return makeError(ErrorCode::Format,
                             at + ".origin: expected a string, found " + jsonTypeName(originValue));
        const std::string origin = originValue.get<std::string>();
        if (origin == "sampled")
            e.origin = TokenOrigin::Sampled;
        else if (origin == "take")
            e.origin = TokenOrigin::Take;
        else if (origin == "manual")
            e.origin = TokenOrigin::Manual;
        else
            return makeError(ErrorCode::Format,
                             at + ".origin: '" + origin + "' (expected sampled, take or manual)");
        if (e.code < -1 || !(e.probability >= 0.0f && e.probability <= 1.0f))
            return makeError(ErrorCode::Value, at + ": code or probability out of range");
        p.track.tokens.push_back(e);
    }
    p.track.sampling.assign(p.track.tokens.size(), SamplingParams{});
    if (j.contains("sampling")) {
        if (!j["sampling"].is_array())
            return makeError(ErrorCode::Format, name + ": sampling: expected an array");
        std::vector<bool> covered(p.track.tokens.size(), false);
        for (size_t i = 0; i < j["sampling"].size(); ++i) {
            const Json& r = j["sampling"][i];
            const std::string at = name + ": sampling[" + std::to_string(i) + "]";
            if (!r.is_object() || !r.value("begin", Json()).is_number_integer() ||
                !r.value("end", Json()).is_number_integer() ||
                !r.value("temperature", Json()).is_number() ||
                !r.value("top_p", Json()).is_number())
                return makeError(ErrorCode::Format,
                                 at + ": expected {begin, end, temperature, top_p}");
            const int begin = r["begin"].get<int>(), end = r["end"].get<int>();
            const double t = r["temperature"].get<double>(), tp = r["top_p"].get<double>();
            if (begin < 0 || end > int(p.track.tokens.size()) || begin >= end)
                return makeError(ErrorCode::Value, at + ": window range [" + std::to_string(begin) +
                                                       ", " + std::to_string(end) +
                                                       ") out of range");
            if (!(t > 0.0 && t <= 10.0) || !(tp > 0.0 && tp <= 1.0))
                return makeError(ErrorCode::Value,
                                 at + ": temperature must be in (0, 10] and top_p in (0, 1]");
            // Projects written before guidance existed sampled without it.
            const Json guidance = r.value("guidance", Json(1.0));
            if (!guidance.is_number() || !(guidance.get<double>() >= 0.0) ||
                !(guidance.get<double>() <= 10.0))
                return makeError(ErrorCode::Value, at + ": guidance must be a number in [0, 10]");
            // Steering (optional): strengths per intent.
            std::array<double, kIntents> steer{};
            if (r.contains("steer")) {
                const Json& st = r["steer"];
                if (!st.is_object())
                    return makeError(ErrorCode::Format, at + ": steer: expected an object");
                for (auto it = st.begin(); it != st.end(); ++it) {
                    const int intent = intentFromName(it.key());
                    if (intent < 0)
                        return makeError(ErrorCode::Format, at + ": steer: unknown intent '" +
                                                                it.key() +
                                                                "' (nod, smile, brow, calm)");
                    if (!it.value().is_number() ||
                        !(std::abs(it.value().get<double>()) <= kMaxSteer))
                        return makeError(ErrorCode::Value, at + ": steer: " + it.key() +
                                                               " must be a number in [-3, 3]");
                    steer[size_t(intent)] = it.value().get<double>();
                }
            }
            for (int k = begin; k < end; ++k) {
                p.track.sampling[size_t(k)] = {t, tp, guidance.get<double>(), steer};
                covered[size_t(k)] = true;
            }
        }
        for (size_t k = 0; k < covered.size(); ++k)
            if (!covered[k])
                return makeError(ErrorCode::Format, name + ": sampling: window " +
                                                        std::to_string(k) + " has no settings");
    }
    // Intensity and smoothing (optional; projects without edits of that kind have none).
    if (j.contains("adjustments")) {
        if (!j["adjustments"].is_array())
            return makeError(ErrorCode::Format, name + ": adjustments: expected an array");
        const int frames = int(p.track.tokens.size()) * kWindowFrames;
        for (size_t i = 0; i < j["adjustments"].size(); ++i) {
            const Json& r = j["adjustments"][i];
            const std::string at = name + ": adjustments[" + std::to_string(i) + "]";
            if (!r.is_object() || !r.value("begin_frame", Json()).is_number_integer() ||
                !r.value("end_frame", Json()).is_number_integer() ||
                !r.value("expression_gain", Json()).is_number() ||
                !r.value("rotation_gain", Json()).is_number() ||
                !r.value("smoothing_frames", Json()).is_number() ||
                !r.value("edge_frames", Json()).is_number_integer())
                return makeError(ErrorCode::Format,
                                 at + ": expected {begin_frame, end_frame, expression_gain, "
                                      "rotation_gain, smoothing_frames, edge_frames}");
            for (const char* key : {"begin_frame", "end_frame", "edge_frames"}) {
                const int64_t v = r[key].get<int64_t>();
                if (v < 0 || v > int64_t(frames))
                    return makeError(ErrorCode::Value, at + ": " + key + ": " + std::to_string(v) +
                                                           " is outside the "
                                                           "clip's windows (0.." +
                                                           std::to_string(frames) + ")");
            }
            MotionAdjustment m;
            m.begin = r["begin_frame"].get<int>();
            m.end = r["end_frame"].get<int>();
            m.expressionGain = r["expression_gain"].get<double>();
            m.rotationGain = r["rotation_gain"].get<double>();
            m.smoothingFrames = r["smoothing_frames"].get<double>();
            m.edgeFrames = r["edge_frames"].get<int>();
            LS_TRY(checkAdjustment(m, frames, at));
            p.track.adjustments.push_back(m);
        }
    }
    return p;
}

Result<Project> readProject(const std::string& path) {
    LS_ASSIGN_OR_RETURN(std::string text, readFileText(path));
    return parseProject(text, path, fs::absolute(path).parent_path().string());
}

std::string recoveryDirectory() {
    if (const char* env = std::getenv("LS_RECOVERY_DIR"); env && *env)
        return env;
    fs::path base;
    if (const char* state = std::getenv("XDG_STATE_HOME"); state && *state)
        base = state;
    else if (const char* home = std::getenv("HOME"); home && *home)
        base = fs::path(home) / ".local" / "state";
    else
        base = fs::temp_directory_path();
    return (base / "listener-studio" / "recovery").string();
}

std::vector<std::string> recoveryFiles(const std::string& directory) {
    std::vector<std::string> out;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(directory, ec)) {
        if (!entry.is_regular_file() || entry.path().extension() != kProjectExtension)
            continue;
        // "studio-<pid>.lsproj" of a studio that is still running is its live autosave.
        const std::string stem = entry.path().stem().string();
        if (stem.rfind("studio-", 0) == 0) {
            const long pid = std::strtol(stem.c_str() + 7, nullptr, 10);
            if (pid > 0 && pid != long(::getpid()) && ::kill(pid_t(pid), 0) == 0)
                continue;
        }
        out.push_back(entry.path().string());
    }
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace ls
