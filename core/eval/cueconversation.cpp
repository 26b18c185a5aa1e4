#include "core/eval/cueconversation.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/motion/flamejson.h"

namespace fs = std::filesystem;

namespace ls {

namespace {

Result<int> requireInt(const Json& object, const std::string& key, const std::string& where) {
    LS_ASSIGN_OR_RETURN(double v, requireNumber(object, key, where));
    if (std::floor(v) != v)
        return makeError(
            ErrorCode::Value,
            where + ": field '" + key + "': expected an integer, found " + std::to_string(v));
    return int(v);
}

Status optionalInt(const Json& object, const std::string& key, const std::string& where, int& out) {
    if (!object.contains(key))
        return {};
    LS_ASSIGN_OR_RETURN(out, requireInt(object, key, where));
    return {};
}

Status optionalNumber(const Json& object, const std::string& key, const std::string& where,
                      double& out) {
    if (!object.contains(key))
        return {};
    LS_ASSIGN_OR_RETURN(out, requireNumber(object, key, where));
    return {};
}

bool hasEvents(const fs::path& folder) {
    std::error_code ec;
    return fs::is_regular_file(folder / "events.json", ec);
}

// The first of `names` that exists in `folder`, or "".
std::string firstExisting(const fs::path& folder, const std::vector<std::string>& names) {
    std::error_code ec;
    for (const std::string& n : names)
        if (fs::is_regular_file(folder / n, ec))
            return (folder / n).string();
    return "";
}

}  // namespace

Result<std::vector<SynthEvent>> parseSynthEvents(const Json& log, const std::string& where) {
    LS_ASSIGN_OR_RETURN(const Json* list, requireField(log, "events", where));
    if (!list->is_array())
        return makeError(ErrorCode::Format,
                         where + ": field 'events': expected array, found " + jsonTypeName(*list));
    std::vector<SynthEvent> events;
    for (size_t i = 0; i < list->size(); ++i) {
        const Json& j = (*list)[i];
        const std::string at = where + ": events[" + std::to_string(i) + "]";
        if (!j.is_object())
            return makeError(ErrorCode::Format, at + ": expected object, found " + jsonTypeName(j));
        SynthEvent e;
        LS_ASSIGN_OR_RETURN(e.type, requireString(j, "type", at));
        LS_ASSIGN_OR_RETURN(e.frame, requireInt(j, "frame", at));
        e.endFrame = e.frame;
        LS_TRY(optionalInt(j, "end_frame", at, e.endFrame));
        if (j.contains("response")) {
            LS_ASSIGN_OR_RETURN(e.response, requireString(j, "response", at));
        }
        LS_TRY(optionalInt(j, "response_frame", at, e.responseFrame));
        LS_TRY(optionalInt(j, "response_end_frame", at, e.responseEndFrame));
        LS_TRY(optionalInt(j, "lag_frames", at, e.lagFrames));
        LS_TRY(optionalInt(j, "nod_cycles", at, e.nodCycles));
        LS_TRY(optionalNumber(j, "nod_frequency_hz", at, e.nodFrequencyHz));
        LS_TRY(optionalNumber(j, "amplitude", at, e.amplitude));
        events.push_back(std::move(e));
    }
    std::stable_sort(events.begin(), events.end(),
                     [](const SynthEvent& a, const SynthEvent& b) { return a.frame < b.frame; });
    return events;
}

Result<std::vector<std::string>> findConversationFolders(const std::vector<std::string>& paths) {
    std::vector<std::string> out;
    for (const std::string& path : paths) {
        std::error_code ec;
        const fs::path p(path);
        if (!fs::is_directory(p, ec))
            return makeError(ErrorCode::NotFound, path + ": expected a conversation folder, " +
                                                      "not found or not a folder");
        if (hasEvents(p) && !firstExisting(p, {"listener_motion.npy", "listener.json"}).empty()) {
            out.push_back(p.string());
            continue;
        }
        std::vector<std::string> found;
        for (const fs::directory_entry& d : fs::directory_iterator(p, ec))
            if (d.is_directory(ec) && d.path().filename().string().rfind("conv_", 0) == 0 &&
                hasEvents(d.path()))
                found.push_back(d.path().string());
        if (found.empty() && fs::is_directory(p / "conversations", ec))
            return makeError(ErrorCode::NotFound,
                             path +
                                 ": a corpus folder; pass its conversations/test (or train) "
                                 "folder, or single conv_* folders");
        if (found.empty())
            return makeError(ErrorCode::NotFound,
                             path +
                                 ": expected events.json (a conversation folder) or conv_* "
                                 "subfolders holding one, found neither");
        std::sort(found.begin(), found.end());
        out.insert(out.end(), found.begin(), found.end());
    }
    return out;
}

Result<CueConversation> readCueConversation(const std::string& folder, bool needSpeaker) {
    const fs::path dir(folder);
    const std::string eventsPath = (dir / "events.json").string();
    if (!hasEvents(dir))
        return makeError(ErrorCode::NotFound, eventsPath + ": event log not found");
    LS_ASSIGN_OR_RETURN(Json log, readJsonFile(eventsPath));
    CueConversation conv;
    conv.folder = folder;
    const fs::path clean = dir.lexically_normal();
    const fs::path name =
        clean.filename().empty() ? clean.parent_path().filename() : clean.filename();
    const fs::path parent =
        (clean.filename().empty() ? clean.parent_path() : clean).parent_path().filename();
    conv.id = (parent == "train" || parent == "test" || parent == "val")
                  ? parent.string() + "/" + name.string()
                  : name.string();
    LS_ASSIGN_OR_RETURN(conv.events, parseSynthEvents(log, eventsPath));
    conv.simulation = log.contains("simulation") && log["simulation"].is_boolean() &&
                      log["simulation"].get<bool>();
    double fps = kDefaultFps;
    LS_TRY(optionalNumber(log, "fps", eventsPath, fps));

    const std::string listenerPath = firstExisting(dir, {"listener_motion.npy", "listener.json"});
    if (listenerPath.empty())
        return makeError(ErrorCode::NotFound,
                         (dir / "listener_motion.npy").string() +
                             ": listener motion not found (nor listener.json)");
    LS_ASSIGN_OR_RETURN(conv.listener, readMotionFile(listenerPath, fps));
    int frames = conv.listener.frames();
    LS_TRY(optionalInt(log, "frames", eventsPath, frames));
    if (frames != conv.listener.frames())
        return makeError(ErrorCode::Mismatch, eventsPath + ": field 'frames' is " +
                                                  std::to_string(frames) + ", but " + listenerPath +
                                                  " has " + std::to_string(conv.listener.frames()) +
                                                  " frames");
    const std::string speakerPath = firstExisting(dir, {"speaker_motion.npy", "speaker.json"});
    if (!speakerPath.empty()) {
        LS_ASSIGN_OR_RETURN(conv.speaker, readMotionFile(speakerPath, fps));
        if (conv.speaker.frames() != conv.listener.frames())
            return makeError(ErrorCode::Mismatch, speakerPath + ": " +
                                                      std::to_string(conv.speaker.frames()) +
                                                      " frames, but " + listenerPath + " has " +
                                                      std::to_string(conv.listener.frames()));
    } else if (needSpeaker) {
        return makeError(ErrorCode::NotFound, (dir / "speaker_motion.npy").string() +
                                                  ": speaker motion not found (nor speaker.json)");
    }
    const std::string wav = firstExisting(dir, {"speaker.wav"});
    if (!wav.empty()) {
        LS_ASSIGN_OR_RETURN(conv.speakerAudio, readWav(wav));
        conv.audioPath = wav;
    } else {
        conv.audioPath =
            firstExisting(dir, {"speaker.mp4", "speaker.mkv", "speaker.mov", "speaker.m4a",
                                "speaker.flac", "speaker.mp3", "speaker.ogg"});
    }
    return conv;
}

}  // namespace ls
