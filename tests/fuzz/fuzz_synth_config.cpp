// libFuzzer entry: a synth config (bare, or a corpus' synth_config.json) parses to a config or
// an error for any text, never crashes; an accepted config writes back and parses again.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/base/json.h"
#include "core/synth/synthconfig.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    auto json = ls::parseJson(text, "fuzz.json");
    if (!json.ok())
        return 0;
    uint64_t seed = 0;
    auto config = ls::parseSynthConfig(*json, "fuzz.json", &seed);
    if (!config.ok())
        return 0;
    if (!ls::SynthConfig::fromJson(config->toJson(), "fuzz-again.json").ok())
        __builtin_trap();
    return 0;
}
