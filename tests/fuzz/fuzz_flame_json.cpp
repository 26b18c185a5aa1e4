// libFuzzer entry: parseFlameJson (FLAME sequence JSON, and the speaker tracks the tracker
// writes in that format) returns a value or an error for any text, never crashes; what it
// accepts writes back and parses to the same motion.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/motion/flamejson.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    auto sequence = ls::parseFlameJson(text, "fuzz.json");
    if (!sequence.ok())
        return 0;
    auto again = ls::parseFlameJson(ls::toFlameJson(*sequence), "fuzz-again.json");
    if (!again.ok() || again->motion.frames() != sequence->motion.frames() ||
        again->motion.data() != sequence->motion.data())
        __builtin_trap();
    return 0;
}
