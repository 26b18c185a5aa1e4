#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/base/result.h"
#include "core/model/trainer.h"

namespace ls {

// The processes of a job that splits work by item (batch generation, evaluation) across ranks,
// joined like a data-parallel training run (WorldOptions; c10d's TCPStore and Gloo underneath,
// docs/model.md, "Distributed training"). Torch-free; the exchanges are small.
class Job {
public:
    // Size 1: alone (no rendezvous). Errors as Collective::join's: a rank that does not join,
    // an unreachable master, a port in use.
    static Result<std::unique_ptr<Job>> join(const WorldOptions& world);
    ~Job();

    int rank() const { return m_rank; }
    int size() const { return m_size; }
    // Whether item i (of a list every rank sees in the same order) is this rank's.
    bool owns(size_t item) const { return item % size_t(m_size) == size_t(m_rank); }

    // Every rank's `text`, in rank order, on every rank (waits for all). An error names a rank
    // that stopped or cannot be reached.
    Result<std::vector<std::string>> allGather(const std::string& text, const std::string& during);

    // Whether `error` (of join) says rank 0 could not host the job because its port is taken:
    // a launcher that chose the port may retry with another.
    static bool isPortInUse(const Error& error);

private:
    struct Impl;
    Job() = default;
    std::unique_ptr<Impl> m_impl;
    int m_rank = 0, m_size = 1;
};

}  // namespace ls
