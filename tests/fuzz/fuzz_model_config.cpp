// libFuzzer entry: a model config JSON parses to a validated config or an error for any text,
// never crashes; an accepted config writes back and parses again.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/base/json.h"
#include "core/model/modelconfig.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    auto json = ls::parseJson(text, "fuzz.json");
    if (!json.ok())
        return 0;
    auto config = ls::ModelConfig::fromJson(*json, "fuzz.json");
    if (!config.ok())
        return 0;
    if (!ls::ModelConfig::fromJson(config->toJson(), "fuzz-again.json").ok())
        __builtin_trap();
    return 0;
}
