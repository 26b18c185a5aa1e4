// libFuzzer entry: parseProject (.lsproj) returns a value or an error for any text, never
// crashes; what it accepts writes back and parses to the same track.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/session/project.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    auto project = ls::parseProject(text, "fuzz.lsproj", "/projects/take");
    if (!project.ok())
        return 0;
    auto again = ls::parseProject(ls::projectToJson(*project, "/projects/take"),
                                  "fuzz-again.lsproj", "/projects/take");
    if (!again.ok() || again->track.tokens.size() != project->track.tokens.size() ||
        again->seed != project->seed || again->face != project->face)
        __builtin_trap();
    for (size_t k = 0; k < project->track.tokens.size(); ++k)
        if (again->track.tokens[k].code != project->track.tokens[k].code ||
            !(again->track.sampling[k] == project->track.sampling[k]))
            __builtin_trap();
    return 0;
}
