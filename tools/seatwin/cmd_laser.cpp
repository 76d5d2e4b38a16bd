// Commands of the laser family (registered from main.cpp): `seatwin cone-study`, `seatwin laser-scan` and `seatwin
// laser-calibrate`, studies that run the sibling executable seatwin-study (studies/; cmd_bench.h), with their options.
#include "tools/seatwin/cmd_bench.h"
#include "tools/seatwin/command.h"

namespace seatwin::tools {

void RegisterLaserCommands(CLI::App& app, CLI::App& /*bench*/, CommandContext& /*ctx*/) {
  AddForwardingCommand(
      app, "cone-study",
      "Plane vs elliptical-cone limits of the refracted laser sheet (Palomer Ch.7 §7.2.1, Figs 7.5-7.7)",
      "seatwin-study", {"cone-study"});
  AddForwardingCommand(app, "laser-scan",
                       "Scan a flat tank wall with a ball in front: PLY cloud with truth columns, first images as "
                       "EXR and PNG",
                       "seatwin-study", {"laser-scan"});
  AddForwardingCommand(app, "laser-calibrate",
                       "Laser scanner calibration from images (Ch.6 §4.1): render a truth scanner's calibration set "
                       "and calibrate from its images alone, or calibrate a lab's set (--images DIR)",
                       "seatwin-study", {"laser-calibrate"});
}

}  // namespace seatwin::tools
