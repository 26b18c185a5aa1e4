#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/base/progress.h"
#include "core/base/result.h"
#include "core/session/clip.h"
#include "core/session/session.h"

namespace ls {

inline constexpr int kProjectVersion = 1;
inline constexpr const char* kProjectFormat = "listener-studio/project";
inline constexpr const char* kProjectExtension = ".lsproj";

// A studio project (docs/formats.md, "Project file"): the clip's files, the model, the face,
// the project seed and the whole token track with its sampling settings. Reopening a project
// reproduces the listener motion bit-identically.
struct Project {
    ClipSources clip;            // absolute paths in memory; relative to the project file on disk
    std::string modelPath;       // the bundle (.lsm)
    std::string modelId;         // ModelBundle::id() it was made with
    std::string face = "proxy";  // "proxy" or the path of a FLAME .npz
    uint64_t seed = 1;
    TrackState track;
};

// The project describing `session` as it is now.
Project projectFromSession(const Session& session, const std::string& face = "proxy");

// Writes JSON atomically (temp file + rename); paths are stored relative to the project's
// folder when they are inside it or a sibling tree, absolute otherwise.
Status writeProject(const std::string& path, const Project& project);
std::string projectToJson(const Project& project, const std::string& baseDir);

// Reads and validates (format, version, fields, per-window values); relative paths are
// resolved against the project's folder. Errors name the file and the field.
Result<Project> readProject(const std::string& path);
Result<Project> parseProject(const std::string& text, const std::string& name,
                             const std::string& baseDir);

// Loads the clip and model of `project`, checks the model is the one the project was made with
// (Mismatch naming both ids otherwise) and restores the track.
Result<std::unique_ptr<Session>> openProject(const Project& project,
                                             Progress& progress = nullProgress());

// Crash recovery. Autosaves live in `recoveryDirectory()` ($XDG_STATE_HOME or
// ~/.local/state, then listener-studio/recovery; LS_RECOVERY_DIR overrides it), one file per
// running studio; a clean exit deletes its file, so any file left there on start is a session
// that did not end cleanly. recoveryFiles leaves out the autosaves of studios still running.
std::string recoveryDirectory();
std::vector<std::string> recoveryFiles(const std::string& directory = recoveryDirectory());

}  // namespace ls
