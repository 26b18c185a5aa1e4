#pragma once

// The processes of a data-parallel training run, over libtorch's c10d: a TCPStore rendezvous at
// the master's address and a Gloo process group (docs/model.md, "Distributed training"). The
// c10d headers stay in collective.cpp.
#include <torch/torch.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/base/result.h"
#include "core/model/nn/layers.h"
#include "core/model/trainer.h"

namespace ls::nn {

// A collective operation failed: a process stopped, could not be reached or timed out. The
// message names the rank and host where that is known.
class CollectiveFailure : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class Collective final : public BatchReducer {
public:
    // Joins the job: rank 0 hosts the rendezvous at world.masterHost:masterPort. Errors name
    // the ranks that did not join within world.timeoutSeconds, an unreachable master or a port
    // in use.
    static Result<std::unique_ptr<Collective>> join(const WorldOptions& world);
    ~Collective() override;

    int rank() const { return m_rank; }
    int size() const { return m_size; }
    // "rank 1 (host, pid 123)".
    std::string describeRank(int rank) const;

    // Sum over the processes, in place; every process ends with the same bits. `during` names
    // the work for a failure's message. Throw CollectiveFailure.
    void allReduceSum(torch::Tensor& t) override;
    void allReduceSum(std::vector<torch::Tensor>& tensors, const std::string& during);
    // Root's values on every process.
    void broadcast(std::vector<torch::Tensor>& tensors, int root, const std::string& during);
    // The processes' `local` tensors (same shape on each) concatenated along dim 0 in rank order.
    torch::Tensor allGather(const torch::Tensor& local, const std::string& during);

    // Totals since joining: bytes this process put into exchanges, exchanges (each one
    // collective operation on one tensor), and seconds spent waiting in them.
    int64_t bytesReduced() const { return m_bytes; }
    int64_t exchanges() const { return m_exchanges; }
    double communicationSeconds() const { return m_seconds; }

    void setActivity(std::string activity) { m_activity = std::move(activity); }

private:
    struct Impl;
    Collective() = default;
    [[noreturn]] void fail(const std::exception& e, const std::string& during) const;

    std::unique_ptr<Impl> m_impl;
    int m_rank = 0, m_size = 1;
    std::vector<std::string> m_hosts;  // "host, pid N" per rank
    int64_t m_bytes = 0, m_exchanges = 0;
    double m_seconds = 0;
    std::string m_activity;
};

// The gradients of a module's parameters averaged across processes after each backward pass:
// flattened into buckets of at most bucketBytes (one all-reduce each, not one per tensor),
// together with each process' loss share and stop request, so that every process applies the
// same optimiser step and stops at the same step.
class GradientSync {
public:
    GradientSync(Collective& collective, std::vector<torch::Tensor> parameters,
                 int64_t bucketBytes = int64_t(8) << 20);

    struct Requests {
        bool cancel = false;     // the user cancelled (Ctrl-C)
        bool outOfTime = false;  // the run's wall-clock budget is spent
    };
    struct Agreed {
        double loss = 0;      // the sum of the processes' loss shares: the global batch's loss
        Requests stop;        // what some process asked for, to happen after this step everywhere
        torch::Tensor extra;  // the sum of the processes' `extra` values
    };
    // After backward: replaces every gradient with the sum over the processes (a parameter
    // without a gradient on any process keeps none). `extra` (float32, the same length on every
    // process, optional) is summed in the same exchange. Throws CollectiveFailure.
    Agreed reduce(double lossShare, Requests requests, const std::string& during,
                  const torch::Tensor& extra = {});

    int64_t bytesPerStep() const;
    int buckets() const { return int(m_buckets.size()); }

private:
    Collective& m_collective;
    std::vector<torch::Tensor> m_parameters;
    std::vector<std::pair<size_t, size_t>> m_buckets;  // [first, last) parameter per bucket
};

// Rank root's parameters and buffers on every process (a run starts from one state).
void broadcastModule(Collective& collective, torch::nn::Module& module, int root,
                     const std::string& during);

}  // namespace ls::nn
