// libFuzzer entry: parseNpy must return a value or an error for any bytes, never crash.
#include <cstddef>
#include <cstdint>

#include "core/base/npyarray.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    ls::NpyLimits limits;
    limits.maxBytes = uint64_t(64) << 20;  // keep the fuzzer's memory bounded
    auto result = ls::parseNpy(data, size, "fuzz.npy", limits);
    if (result.ok()) {
        // Whatever parses must serialise and parse back to the same shape.
        const auto bytes = ls::serializeNpy(*result);
        auto again = ls::parseNpy(bytes.data(), bytes.size(), "again.npy", limits);
        if (!again.ok() || again->shape != result->shape)
            __builtin_trap();
    }
    return 0;
}
