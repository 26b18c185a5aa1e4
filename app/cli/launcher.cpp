#include "app/cli/launcher.h"

#include <fcntl.h>
#include <netinet/in.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "core/base/cpuset.h"
#include "core/model/job.h"

namespace ls::cli {

namespace {

volatile std::sig_atomic_t g_stop = 0;  // signals received

void onStop(int) {
    g_stop = g_stop + 1;
}

std::string describeStatus(int status) {
    if (WIFEXITED(status))
        return "exited with status " + std::to_string(WEXITSTATUS(status));
    if (WIFSIGNALED(status))
        return "was killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
               strsignal(WTERMSIG(status)) + ")";
    return "stopped";
}

std::string seconds(double s) {
    char text[32];
    std::snprintf(text, sizeof(text), "%g", s);
    return text;
}

bool succeededOrInterrupted(int status) {
    return WIFEXITED(status) && (WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 130);
}

}  // namespace

std::vector<std::string> withoutOptions(const std::vector<std::string>& arguments,
                                        const std::vector<std::string>& drop) {
    std::vector<std::string> out;
    for (size_t i = 0; i < arguments.size(); ++i) {
        bool skip = false;
        for (const std::string& name : drop) {
            if (arguments[i] == name) {
                skip = true;
                ++i;  // its value
                break;
            }
            if (arguments[i].rfind(name + "=", 0) == 0) {
                skip = true;
                break;
            }
        }
        if (!skip)
            out.push_back(arguments[i]);
    }
    return out;
}

int freeLoopbackPort() {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0)
        return 0;
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    address.sin_port = 0;
    socklen_t length = sizeof(address);
    int port = 0;
    if (bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0 &&
        getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0)
        port = ntohs(address.sin_port);
    close(fd);
    return port;
}

void addParallelOptions(CLI::App* cmd, ParallelOptions& o, const std::string& what) {
    const char* group = "Parallel work (docs/model.md, \"Distributed training\")";
    CLI::Option* nproc = cmd->add_option("--nproc", o.nproc,
                                         "Run N local processes (ranks) that share " + what +
                                             ", over the loopback interface")
                             ->check(CLI::Range(1, 256))
                             ->group(group);
    CLI::Option* rank = cmd->add_option("--rank", o.rank,
                                        "This process' rank in a job across machines (0 hosts "
                                        "the rendezvous at --master and writes the results)")
                            ->check(CLI::NonNegativeNumber)
                            ->group(group);
    CLI::Option* world =
        cmd->add_option("--world-size", o.worldSize, "The job's number of ranks (with --rank)")
            ->check(CLI::Range(1, 4096))
            ->group(group);
    CLI::Option* master =
        cmd->add_option("--master", o.master,
                        "HOST:PORT of rank 0's rendezvous, the same on every rank (with --rank)")
            ->group(group);
    cmd->add_option("--timeout", o.timeout,
                    "Seconds to wait for the other ranks to join, and for any one exchange (also "
                    "while rank 0 works alone; a rank that dies is noticed at once)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(group);
    cmd->add_flag_function(
           "--no-cpu-binding", [&o](int64_t) { o.bindCpus = false; },
           "With --nproc: let the scheduler place the ranks (by default each rank runs on its "
           "own CPUs when all ranks' threads fit the CPUs this process may use)")
        ->group(group);
    rank->needs(world)->needs(master)->excludes(nproc);
    world->needs(rank);
    master->needs(rank);
}

bool worldFromOptions(const ParallelOptions& o, WorldOptions& world, std::string& error) {
    world = WorldOptions{};
    if (o.rank < 0)
        return true;
    world.rank = o.rank;
    world.size = o.worldSize;
    world.timeoutSeconds = o.timeout;
    const size_t colon = o.master.rfind(':');
    bool valid = colon != std::string::npos && colon > 0 && colon + 1 < o.master.size();
    if (valid) {
        world.masterHost = o.master.substr(0, colon);
        try {
            size_t used = 0;
            world.masterPort = std::stoi(o.master.substr(colon + 1), &used);
            valid = used == o.master.size() - colon - 1 && world.masterPort > 0 &&
                    world.masterPort < 65536;
        } catch (const std::exception&) {
            valid = false;
        }
    }
    if (!valid) {
        error = "--master " + o.master + ": expected HOST:PORT";
        return false;
    }
    if (o.rank >= o.worldSize) {
        error = "--rank " + std::to_string(o.rank) + " is outside --world-size " +
                std::to_string(o.worldSize);
        return false;
    }
    return true;
}

namespace {

// The CPUs each rank is bound to (LocalJob::bindCpus): one slice per rank, or none at all.
std::vector<std::vector<int>> cpuSlicesOf(const LocalJob& job) {
    std::vector<std::vector<int>> slices;
    if (!job.bindCpus)
        return slices;
    const std::vector<int> cpus = allowedCpus();
    for (int r = 0; r < job.ranks; ++r) {
        std::vector<int> slice = cpuSliceOfRank(cpus, job.ranks, job.threadsPerRank, r);
        if (slice.empty())
            return {};
        slices.push_back(std::move(slice));
    }
    return slices;
}

// One start of the job's ranks on `port`, rank r bound to slices[r] when given; sets portTaken
// when rank 0 could not bind it (the other ranks are then killed at once).
int runAttempt(const LocalJob& job, const std::vector<std::vector<int>>& slices,
               const char* command, int port, bool& portTaken) {
    portTaken = false;
    const pid_t launcher = getpid();
    std::vector<pid_t> pids(size_t(job.ranks), -1);
    std::vector<int> statuses(size_t(job.ranks), 0);
    for (int r = 0; r < job.ranks; ++r) {
        const std::vector<int> slice = slices.empty() ? std::vector<int>{} : slices[size_t(r)];
        std::vector<std::string> args{"listener-cli"};
        args.insert(args.end(), job.arguments.begin(), job.arguments.end());
        for (const std::string& a : {std::string("--rank"), std::to_string(r),
                                     std::string("--world-size"), std::to_string(job.ranks),
                                     std::string("--master"), "127.0.0.1:" + std::to_string(port),
                                     std::string("--timeout"), seconds(job.timeoutSeconds)})
            args.push_back(a);
        if (job.threadsOption) {
            args.push_back("--threads");
            args.push_back(std::to_string(job.threadsPerRank));
        }
        std::vector<char*> argv;
        for (std::string& a : args)
            argv.push_back(a.data());
        argv.push_back(nullptr);
        const pid_t pid = fork();
        if (pid == 0) {
            // Its own process group: a Ctrl-C at the terminal reaches the launcher, which passes
            // it on once; and it goes when the launcher goes.
            setpgid(0, 0);
            prctl(PR_SET_PDEATHSIG, SIGTERM);
            if (getppid() != launcher)
                _exit(1);
            // Ignored until the rank installs its own handler (CliProgress): a Ctrl-C that comes
            // while it loads would otherwise kill it; ignoring survives exec, a handler would not.
            signal(SIGINT, SIG_IGN);
            signal(SIGTERM, SIG_DFL);
            signal(SIGHUP, SIG_DFL);
            // The command the user typed, for the ranks' provenance records.
            setenv("LS_JOB_COMMAND", job.command.c_str(), 1);
            bindToCpus(slice);  // before exec: every thread the rank starts inherits it
            if (!job.threadsOption)
                setenv("OMP_NUM_THREADS", std::to_string(job.threadsPerRank).c_str(), 1);
            if (!job.logPath.empty()) {
                const int log = open(job.logPath.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
                if (log >= 0) {
                    dup2(log, STDOUT_FILENO);
                    dup2(log, STDERR_FILENO);
                    close(log);
                }
            }
            execv("/proc/self/exe", argv.data());
            std::fprintf(stderr, "listener-cli %s: cannot start rank %d: %s\n", command, r,
                         std::strerror(errno));
            _exit(127);
        }
        if (pid < 0) {
            std::fprintf(stderr, "listener-cli %s: cannot start rank %d: %s\n", command, r,
                         std::strerror(errno));
            for (pid_t p : pids)
                if (p > 0)
                    kill(p, SIGKILL);
            for (pid_t p : pids)
                if (p > 0)
                    waitpid(p, nullptr, 0);
            return 1;
        }
        pids[size_t(r)] = pid;
    }

    using Clock = std::chrono::steady_clock;
    int alive = job.ranks, failed = -1;
    std::sig_atomic_t forwarded = 0;
    bool killed = false;
    Clock::time_point deadline{};
    while (alive > 0) {
        if (g_stop != forwarded) {  // each Ctrl-C once to every rank
            forwarded = g_stop;
            for (int r = 0; r < job.ranks; ++r)
                if (pids[size_t(r)] > 0)
                    kill(pids[size_t(r)], SIGINT);
        }
        int status = 0;
        const pid_t done = waitpid(-1, &status, WNOHANG);
        if (done > 0) {
            for (int r = 0; r < job.ranks; ++r) {
                if (pids[size_t(r)] != done)
                    continue;
                pids[size_t(r)] = -1;
                statuses[size_t(r)] = status;
                --alive;
                if (r == 0 && WIFEXITED(status) && WEXITSTATUS(status) == kExitPortInUse) {
                    portTaken = true;  // nothing ran yet: the others go at once
                    for (pid_t p : pids)
                        if (p > 0)
                            kill(p, SIGKILL);
                    continue;
                }
                if (failed < 0 && !portTaken && !succeededOrInterrupted(status)) {
                    failed = r;
                    std::fprintf(stderr, "listener-cli %s: rank %d (pid %d) %s%s\n", command, r,
                                 int(done), describeStatus(status).c_str(),
                                 alive > 0 ? "; stopping the other ranks" : "");
                    deadline = Clock::now() +
                               std::chrono::milliseconds(int64_t((job.timeoutSeconds + 5) * 1000));
                }
            }
            continue;
        }
        if (done < 0 && errno == ECHILD)
            break;
        if (failed >= 0 && !killed && Clock::now() > deadline) {
            for (int r = 0; r < job.ranks; ++r)
                if (pids[size_t(r)] > 0) {
                    std::fprintf(stderr, "listener-cli %s: rank %d did not stop; killing it\n",
                                 command, r);
                    kill(pids[size_t(r)], SIGKILL);
                }
            killed = true;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (failed >= 0 || portTaken)
        return 1;
    const int first = statuses[0];
    return WIFEXITED(first) ? WEXITSTATUS(first) : 1;
}

}  // namespace

int exitStatusFor(const Error& error) {
    return Job::isPortInUse(error) ? kExitPortInUse : 1;
}

int runLocalJob(const LocalJob& job, const char* command) {
    struct sigaction stop {
    }, oldInt{}, oldTerm{}, oldHup{};
    stop.sa_handler = onStop;
    sigemptyset(&stop.sa_mask);
    g_stop = 0;
    sigaction(SIGINT, &stop, &oldInt);
    sigaction(SIGTERM, &stop, &oldTerm);
    sigaction(SIGHUP, &stop, &oldHup);  // a closed terminal stops the ranks as Ctrl-C does
    const std::vector<std::vector<int>> slices = cpuSlicesOf(job);
    if (!slices.empty()) {
        std::string where;
        for (size_t r = 0; r < slices.size(); ++r)
            for (size_t i = 0; i < slices[r].size(); ++i)
                where += (i ? "," : r ? " | " : "") + std::to_string(slices[r][i]);
        std::fprintf(stderr, "listener-cli %s: ranks bound to CPUs %s (--no-cpu-binding: not)\n",
                     command, where.c_str());
    }
    constexpr int kAttempts = 5;
    int code = 1;
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
        int port = freeLoopbackPort();
        if (const char* first = std::getenv("LS_LAUNCHER_FIRST_PORT"); first && attempt == 0)
            port = std::atoi(first);
        if (port <= 0) {
            std::fprintf(stderr, "listener-cli %s: no free port on 127.0.0.1 for the job\n",
                         command);
            break;
        }
        bool portTaken = false;
        code = runAttempt(job, slices, command, port, portTaken);
        if (!portTaken || g_stop)
            break;
        std::fprintf(
            stderr, "listener-cli %s: port %d was taken before rank 0 could host the job%s\n",
            command, port, attempt + 1 < kAttempts ? "; starting again on another port" : "");
    }
    sigaction(SIGINT, &oldInt, nullptr);
    sigaction(SIGTERM, &oldTerm, nullptr);
    sigaction(SIGHUP, &oldHup, nullptr);
    return code;
}

}  // namespace ls::cli
