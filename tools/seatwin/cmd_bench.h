#pragma once
/// @file
/// Commands that `seatwin` forwards to a sibling executable (the file of that name in the directory of
/// /proc/self/exe): `seatwin bench X …` runs `seatwin-bench X …` (bench/), and the studies
/// (`seatwin cone-study`, `seatwin mbes sigma-study`, `seatwin laser-scan`) run `seatwin-study …`
/// (studies/). Every argument after the subcommand, `--help` included, passes through unchanged; the
/// sibling's exit code is seatwin's (the process is replaced). A missing sibling is bad input
/// (sim::InputError, exit code 2) naming the file and the target that builds it.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>
#include <vector>

namespace seatwin::tools {

/// The file `name` beside the running executable (/proc/self/exe).
std::filesystem::path SiblingExecutable(const std::string& name);

/// Adds the subcommand `name` to `parent`; when chosen it execs `executable` (a sibling file name) with
/// `forwarded_path` followed by every argument that came after `name`. The subcommand has no options of
/// its own (not even --help, which the sibling answers).
CLI::App* AddForwardingCommand(CLI::App& parent, const std::string& name, const std::string& description,
                               const std::string& executable, const std::vector<std::string>& forwarded_path);

/// Registers on `bench` one forwarding subcommand per benchmark of seatwin-bench (rays, mbes, mbes-survey,
/// laser, picp, picp-real, vehicle).
void RegisterBenchForwarding(CLI::App& bench);

}  // namespace seatwin::tools
