#pragma once
/// @file
/// How `seatwin-bench` is assembled: each benchmark family registers its subcommands from its own file.
/// `seatwin bench X …` forwards to `seatwin-bench X …` (tools/seatwin/cmd_bench.cpp), so the subcommands,
/// options and `--json` keys here are those of `seatwin bench`.
///
/// Exit codes: 0 success, 1 the benchmark ran but missed its stated goal (or was not deterministic),
/// 2 bad input (sim::InputError, caught in main), 3 an internal error.

#include <CLI/CLI.hpp>

namespace seatwin::bench {

/// Shared state of one invocation; a callback sets `exit_code` when it should not be 0.
struct BenchContext {
  int exit_code = 0;
};

void RegisterRaysBench(CLI::App& app, BenchContext& ctx);     // rays.cpp: `rays`
void RegisterMbesBench(CLI::App& app, BenchContext& ctx);     // mbes.cpp, mbes_survey.cpp: `mbes`, `mbes-survey`
void RegisterLaserBench(CLI::App& app, BenchContext& ctx);    // laser.cpp: `laser`
void RegisterPicpBench(CLI::App& app, BenchContext& ctx);     // picp.cpp, picp_real.cpp: `picp`, `picp-real`
void RegisterVehicleBench(CLI::App& app, BenchContext& ctx);  // vehicle.cpp: `vehicle`

void RegisterMbesSurveyBench(CLI::App& app, BenchContext& ctx);  // mbes_survey.cpp (from RegisterMbesBench)
void RegisterPicpRealBench(CLI::App& app, BenchContext& ctx);    // picp_real.cpp (from RegisterPicpBench)

}  // namespace seatwin::bench
