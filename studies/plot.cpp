#include "studies/plot.h"

#include <sys/wait.h>

#include <cstdlib>

namespace seatwin::studies {
namespace {

constexpr const char* kPython = "/usr/bin/python3";

// a shell word: single-quoted, inner quotes closed and escaped
std::string Quote(const std::string& s) {
  std::string out(1, '\'');
  for (char c : s) {
    if (c == '\'')
      out.append("'\\''");
    else
      out.push_back(c);
  }
  out.push_back('\'');
  return out;
}

}  // namespace

std::string PlotStudy(const std::string& kind, const std::filesystem::path& dir, const std::string& title) {
  const std::filesystem::path script = std::filesystem::path(SEATWIN_SOURCE_DIR) / "studies/plot_study.py";
  if (!std::filesystem::exists(kPython) || !std::filesystem::exists(script))
    return "figures skipped: " + std::string(kPython) + " or " + script.string() + " not found (the CSVs are written)";
  std::string cmd(kPython);
  for (const std::string& arg : {script.string(), kind, dir.string(), title}) {
    if (arg.empty()) continue;
    cmd.push_back(' ');
    cmd.append(Quote(arg));
  }
  const int rc = std::system(cmd.c_str());
  if (rc != 0)
    return "figures not drawn: " + cmd + " exited with " + std::to_string(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1) +
           " (needs python3-matplotlib; the CSVs are written)";
  return "";
}

}  // namespace seatwin::studies
