// libFuzzer entry: parseNpz must return a value or an error for any bytes, never crash.
#include <cstddef>
#include <cstdint>

#include "core/base/npz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    ls::NpyLimits limits;
    limits.maxBytes = uint64_t(64) << 20;
    (void)ls::parseNpz(data, size, "fuzz.npz", limits);
    return 0;
}
