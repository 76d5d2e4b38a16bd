#pragma once
/// @file
/// The one plotting path of the studies: matplotlib from Debian's /usr/bin/python3 on the CSV files a
/// study wrote (studies/plot_study.py, as tools/report/make_report.py draws the run reports). A study
/// writes its CSVs first, then asks for its figures; a missing interpreter or a failed script is a
/// warning, never a failure of the study.

#include <filesystem>
#include <string>

namespace seatwin::studies {

/// Runs `/usr/bin/python3 studies/plot_study.py KIND DIR [TITLE]` (KIND: cone, sigma, laser-wall; see the
/// script for the CSVs each reads and the PNGs it writes).
/// @return "" when every figure was drawn, otherwise the warning to print (what is missing or failed).
std::string PlotStudy(const std::string& kind, const std::filesystem::path& dir, const std::string& title = "");

}  // namespace seatwin::studies
