#pragma once
/// @file
/// Helpers for integration tests that drive the `seatwin` executable (path from $SEATWIN_BINARY, set by
/// CTest) and compare run directories byte for byte.

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace seatwin::test {

/// Path of the seatwin executable under test.
std::string SeatwinBinary();

/// Path of the source tree ($SEATWIN_SOURCE_DIR).
std::filesystem::path SourceDir();

/// Runs `seatwin <args>` with stdout/stderr captured; returns the exit code.
int RunSeatwin(const std::string& args, std::string* output = nullptr);

/// The same, run from the folder `cwd`.
int RunSeatwinIn(const std::filesystem::path& cwd, const std::string& args, std::string* output = nullptr);

/// Writes `scenario_yaml` to dir/scenario.yaml and runs it headless: `seatwin run FILE --quiet --threads 2
/// --no-report --out RUN`; returns the exit code.
int RunScenarioText(const std::filesystem::path& dir, const std::string& scenario_yaml,
                    const std::filesystem::path& run, std::string* output = nullptr);

/// A fresh empty temporary folder for one test.
std::filesystem::path FreshTempDir(const std::string& name);

/// The whole file's bytes (empty if it cannot be opened).
std::string ReadFileBytes(const std::filesystem::path& p);

/// Lists files that differ between two run directories (missing on one side, or different bytes).
/// `manifest.json` is compared with its `created_utc` line removed.
std::vector<std::string> DiffRunDirs(const std::filesystem::path& a, const std::filesystem::path& b);

}  // namespace seatwin::test
