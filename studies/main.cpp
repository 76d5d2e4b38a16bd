// seatwin-study: the studies of seatwin (thesis figures, demo scans), kept out of the product; `seatwin
// cone-study`, `seatwin laser-scan` and `seatwin mbes sigma-study` forward here.
#include <cstdio>
#include <exception>
#include <string>

#include "sim/error.h"
#include "studies/commands.h"

namespace seatwin::studies {

void WarnIfNotPlotted(const std::string& warning) {
  if (!warning.empty()) std::fprintf(stderr, "seatwin-study: warning: %s\n", warning.c_str());
}

}  // namespace seatwin::studies

int main(int argc, char** argv) {
  using namespace seatwin::studies;
  CLI::App app{"seatwin-study: studies of seatwin's sensor models (CSV, JSON and matplotlib figures)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("seatwin-study ") + SEATWIN_VERSION);
  RegisterConeStudy(app);
  RegisterLaserScan(app);
  RegisterLaserCalibrate(app);
  RegisterSigmaStudy(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;  // command-line errors are bad input
  } catch (const seatwin::sim::InputError& e) {
    std::fprintf(stderr, "seatwin-study: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "seatwin-study: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
