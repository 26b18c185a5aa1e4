#include "core/base/memorytuning.h"

#include <malloc.h>

#include <cstdlib>
#include <cstring>

namespace ls {

bool tuneAllocator() {
    static const bool tuned = [] {
        const char* tunables = std::getenv("GLIBC_TUNABLES");
        if (tunables && std::strstr(tunables, "glibc.malloc."))
            return false;
        constexpr int kMiB = 1 << 20;
        bool ok = mallopt(M_MMAP_THRESHOLD, 64 * kMiB) == 1;
        ok = mallopt(M_TRIM_THRESHOLD, 128 * kMiB) == 1 && ok;
        ok = mallopt(M_TOP_PAD, 16 * kMiB) == 1 && ok;
        return ok;
    }();
    return tuned;
}

void releaseFreeMemory() {
    (void)malloc_trim(0);
}

}  // namespace ls
