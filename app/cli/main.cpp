// listener-cli: the command-line face of the Listener Studio core.
#include <cstdio>

#include "app/cli/commands.h"
#include "core/base/memorytuning.h"

namespace {
std::string g_invocation;
std::vector<std::string> g_arguments;
}  // namespace

const std::string& ls::cli::invocation() {
    return g_invocation;
}

const std::vector<std::string>& ls::cli::arguments() {
    return g_arguments;
}

int main(int argc, char** argv) {
    ls::tuneAllocator();  // before the first large allocation
    CLI::App app{
        "listener-cli: synthesise data, train, generate, evaluate, render, track, inspect and "
        "benchmark listener models",
        "listener-cli"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "listener-cli 0.1.0");
    g_invocation = "listener-cli";
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        g_arguments.push_back(arg);
        const bool plain = arg.find_first_of(" \t'\"\\$") == std::string::npos && !arg.empty();
        g_invocation += plain ? " " + arg : " '" + arg + "'";
    }
    int exitCode = 0;
    ls::cli::addSynthCommand(app, exitCode);
    ls::cli::addInfoCommand(app, exitCode);
    ls::cli::addTrainCommand(app, exitCode);
    ls::cli::addGenerateCommand(app, exitCode);
    ls::cli::addEvaluateCommand(app, exitCode);
    ls::cli::addBenchEvalCommand(app, exitCode);
    ls::cli::addBenchCommand(app, exitCode);
    ls::cli::addBenchDistCommand(app, exitCode);
    ls::cli::addRenderCommand(app, exitCode);
    ls::cli::addExportCommand(app, exitCode);
    ls::cli::addTrackCommand(app, exitCode);
    ls::cli::addInspectCommand(app, exitCode);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "listener-cli: internal error: %s\n", e.what());
        return 1;
    }
    return exitCode;
}
