#pragma once
/// @file
/// How the `seatwin` executable is assembled: each command family registers its subcommands on the
/// top-level app (and on the shared `bench` subcommand) from its own cmd_*.cpp.
///
/// Exit codes: 0 success, 1 a run completed but an expectation failed, 2 bad input (sim::InputError,
/// thrown from a callback and caught in main), 3 an internal error.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <map>
#include <string>

namespace seatwin::tools {

/// Shared state of one invocation; a callback sets `exit_code` when it should not be 0.
struct CommandContext {
  int exit_code = 0;
};

/// Renders report/ of a (partial or finished) run directory with tools/report/make_report.py; returns "" or
/// what went wrong. The script runs as a child process that is killed when seatwin dies (PR_SET_PDEATHSIG),
/// so call it from the thread that runs the command (the signal follows the forking thread's exit).
std::string RenderReport(const std::filesystem::path& run_dir, bool quiet);

/// Prints the dr / slam / usbl metrics side by side.
void PrintMetricsTable(const std::map<std::string, double>& metrics);

void RegisterRunCommands(CLI::App& app, CLI::App& bench, CommandContext& ctx);    // cmd_run.cpp
void RegisterSceneCommands(CLI::App& app, CLI::App& bench, CommandContext& ctx);  // cmd_scene.cpp
void RegisterLaserCommands(CLI::App& app, CLI::App& bench, CommandContext& ctx);  // cmd_laser.cpp
void RegisterMbesCommands(CLI::App& app, CLI::App& bench, CommandContext& ctx);   // cmd_mbes.cpp

}  // namespace seatwin::tools
