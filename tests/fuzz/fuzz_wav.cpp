// libFuzzer entry: parseWav returns audio or an error for any bytes, never crashes.
#include <cstddef>
#include <cstdint>

#include "core/audio/audiobuffer.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    auto audio = ls::parseWav(data, size, "fuzz.wav");
    if (audio.ok() && !(audio->sampleRate > 0))
        __builtin_trap();
    return 0;
}
