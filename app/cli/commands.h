#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace ls::cli {

// The command line as typed (program name + quoted arguments), for provenance records.
const std::string& invocation();
// The arguments after the program name, as given (the local launcher re-runs them per rank).
const std::vector<std::string>& arguments();

// Each subcommand registers its options on `app` and runs through the callback it sets. The
// callback stores the process exit code in `exitCode` (0 success, 1 failure, 2 usage).
void addSynthCommand(CLI::App& app, int& exitCode);
void addInfoCommand(CLI::App& app, int& exitCode);
void addTrainCommand(CLI::App& app, int& exitCode);
void addGenerateCommand(CLI::App& app, int& exitCode);
void addBenchCommand(CLI::App& app, int& exitCode);
void addEvaluateCommand(CLI::App& app, int& exitCode);
void addBenchEvalCommand(CLI::App& app, int& exitCode);
void addBenchDistCommand(CLI::App& app, int& exitCode);
void addRenderCommand(CLI::App& app, int& exitCode);
void addExportCommand(CLI::App& app, int& exitCode);
void addTrackCommand(CLI::App& app, int& exitCode);
void addInspectCommand(CLI::App& app, int& exitCode);

}  // namespace ls::cli
