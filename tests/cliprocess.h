#pragma once

// listener-cli runs for tests: started in the background or run to the end, with stdout and
// stderr in one log file. Needs LS_CLI (the binary's path) defined by the test target.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "core/base/fileio.h"

extern char** environ;

namespace ls::test {

struct CliRun {
    bool exited = false;
    int code = -1;
    bool timedOut = false;
    int signal = 0;      // the signal that ended it, if one did
    double seconds = 0;  // from the start (or from the wait's start) to the end
    std::string output;  // stdout and stderr
};

struct CliProcess {
    pid_t pid = -1;
    std::string logPath;
};

// Starts listener-cli with `args`; pid -1 when it could not start.
inline CliProcess startCli(const std::vector<std::string>& args, const std::string& logPath) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, logPath.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    std::vector<std::string> all = {LS_CLI};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    CliProcess process;
    process.logPath = logPath;
    if (posix_spawn(&process.pid, argv[0], &actions, nullptr, argv.data(), environ) != 0)
        process.pid = -1;
    posix_spawn_file_actions_destroy(&actions);
    return process;
}

// Waits for it to end, killing it after timeoutS.
inline CliRun waitCli(const CliProcess& process, double timeoutS = 120) {
    CliRun run;
    if (process.pid <= 0)
        return run;
    const auto start = std::chrono::steady_clock::now();
    const auto deadline = start + std::chrono::milliseconds(int64_t(timeoutS * 1000));
    int status = 0;
    while (::waitpid(process.pid, &status, WNOHANG) == 0) {
        if (std::chrono::steady_clock::now() > deadline) {
            ::kill(process.pid, SIGKILL);
            ::waitpid(process.pid, &status, 0);
            run.timedOut = true;
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    run.exited = !run.timedOut && WIFEXITED(status);
    run.code = run.exited ? WEXITSTATUS(status) : -1;
    run.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    auto text = readFileText(process.logPath);
    run.output = text.ok() ? *text : std::string();
    return run;
}

inline CliRun runCli(const std::vector<std::string>& args, const std::string& logPath,
                     double timeoutS = 120) {
    return waitCli(startCli(args, logPath), timeoutS);
}

}  // namespace ls::test
