#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/base/error.h"
#include "core/model/trainer.h"

namespace ls::cli {

// Local data-parallel jobs: `listener-cli <command> --nproc N` runs N copies of itself on this
// machine, one per rank, joined over the loopback interface (docs/model.md, "Distributed
// training").
struct LocalJob {
    int ranks = 2;
    int threadsPerRank = 1;
    double timeoutSeconds = 300;
    // The command line to run per rank (arguments after the program name), without the
    // launcher's own options; each rank gets --rank R --world-size N --master 127.0.0.1:PORT
    // --threads T appended.
    std::vector<std::string> arguments;
    // Where the ranks' stdout and stderr go (empty: the launcher's own).
    std::string logPath;
    // The threads go as --threads T (training); false: as OMP_NUM_THREADS (libtorch's default
    // thread count, for commands without the option).
    bool threadsOption = true;
    // The launcher's own command line, recorded by the ranks (LS_JOB_COMMAND) in provenance.
    std::string command;
    // Each rank bound to its own CPUs when all ranks' threads fit the CPUs this process may use
    // (cpuSliceOfRank, core/base/cpuset.h); false: the scheduler places them (--no-cpu-binding).
    bool bindCpus = true;
};

// The exit status of a rank 0 that could not host its job because the port was taken
// (Job::isPortInUse); runLocalJob then starts the job again on another port.
constexpr int kExitPortInUse = 75;
// The exit status for a failed command: kExitPortInUse for a port in use, else 1.
int exitStatusFor(const Error& error);

// Runs the job and waits for it. Ctrl-C (SIGINT, SIGTERM or SIGHUP to the launcher) is passed to
// every rank, which stop together after the same step (rank 0 leaves a checkpoint). A rank that
// fails or dies stops the others: the launcher names it, gives the rest the timeout to stop on
// their own and then kills them. The port is one that was free a moment before; when another
// program takes it before rank 0 binds it (rank 0 exits with kExitPortInUse), the other ranks are
// killed and the job starts again on a new port, up to 5 times (the environment variable
// LS_LAUNCHER_FIRST_PORT names the first try's port, for tests). Returns rank 0's exit status
// when every rank succeeded or was interrupted, else 1.
int runLocalJob(const LocalJob& job, const char* command);

// `arguments` without the options named in `drop` (each with its value, as "--x v" or
// "--x=v").
std::vector<std::string> withoutOptions(const std::vector<std::string>& arguments,
                                        const std::vector<std::string>& drop);

// A TCP port on 127.0.0.1 that was free a moment ago; 0 if none could be found.
int freeLoopbackPort();

// The options every command that splits its work across ranks takes (train, generate).
struct ParallelOptions {
    int nproc = 1, rank = -1, worldSize = -1;
    std::string master;
    double timeout = 300;
    bool bindCpus = true;  // false with --no-cpu-binding
};

// Adds --nproc, --rank, --world-size, --master, --timeout and --no-cpu-binding to `cmd`; `what`
// says what the ranks share ("the batch", "the clips").
void addParallelOptions(CLI::App* cmd, ParallelOptions& o, const std::string& what);

// This process' place from --rank/--world-size/--master (size 1 without --rank); false with a
// message in `error` when they are not valid.
bool worldFromOptions(const ParallelOptions& o, WorldOptions& world, std::string& error);

}  // namespace ls::cli
