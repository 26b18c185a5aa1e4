#include "core/base/cpuset.h"

#include <sched.h>

namespace ls {

std::vector<int> allowedCpus() {
    std::vector<int> cpus;
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) != 0)
        return cpus;
    for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &set))
            cpus.push_back(c);
    return cpus;
}

std::vector<int> cpuSliceOfRank(const std::vector<int>& cpus, int ranks, int threads, int rank) {
    if (ranks < 1 || threads < 1 || rank < 0 || rank >= ranks ||
        size_t(ranks) * size_t(threads) > cpus.size())
        return {};
    const auto first = cpus.begin() + long(rank) * threads;
    return std::vector<int>(first, first + threads);
}

bool bindToCpus(const std::vector<int>& cpus) {
    if (cpus.empty())
        return false;
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int c : cpus) {
        if (c < 0 || c >= CPU_SETSIZE)
            return false;
        CPU_SET(c, &set);
    }
    return sched_setaffinity(0, sizeof set, &set) == 0;
}

}  // namespace ls
