#pragma once
/// @file
/// How `seatwin-study` is assembled: each study registers its subcommand from its own file. `seatwin
/// cone-study`, `seatwin laser-scan` and `seatwin mbes sigma-study` forward here with every argument
/// (tools/seatwin/cmd_bench.cpp), so the options and outputs are those of the seatwin commands.
/// Exit codes: 0 success, 2 bad input (sim::InputError, caught in main), 3 an internal error. A figure
/// that cannot be drawn (no python3-matplotlib) is a warning on stderr, not a failure.

#include <CLI/CLI.hpp>

namespace seatwin::studies {

void RegisterConeStudy(CLI::App& app);       // cone_study_command.cpp: `cone-study`
void RegisterLaserScan(CLI::App& app);       // laser_scan_command.cpp: `laser-scan`
void RegisterLaserCalibrate(CLI::App& app);  // laser_calibrate_command.cpp: `laser-calibrate`
void RegisterSigmaStudy(CLI::App& app);      // sigma_study_command.cpp: `mbes sigma-study`

/// Prints a plotting warning (PlotStudy's result) to stderr when there is one.
void WarnIfNotPlotted(const std::string& warning);

}  // namespace seatwin::studies
