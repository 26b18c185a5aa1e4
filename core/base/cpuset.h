#pragma once

#include <vector>

namespace ls {

// The CPUs this process may run on (its affinity mask, which a container's cpuset or `taskset`
// narrows), in increasing order; empty when the mask cannot be read.
std::vector<int> allowedCpus();

// The CPUs local rank `rank` of `ranks`, each running `threads` threads, is bound to: the
// rank's own consecutive slice of `cpus` when every rank's threads fit (ranks x threads <=
// cpus.size()), else empty (leave the scheduler free). Binding each rank to its own cores keeps
// one rank's communication threads from waiting behind another rank's compute (docs/model.md,
// "Distributed training").
std::vector<int> cpuSliceOfRank(const std::vector<int>& cpus, int ranks, int threads, int rank);

// Binds the calling process (all threads it starts afterwards) to `cpus`; false when the kernel
// refuses or `cpus` is empty.
bool bindToCpus(const std::vector<int>& cpus);

}  // namespace ls
