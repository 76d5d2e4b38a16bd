// Commands of the multibeam family (registered from main.cpp): `seatwin mbes sigma-study`, a study that
// runs the sibling executable seatwin-study (studies/; cmd_bench.h), with its options. The multibeam
// benchmarks are `seatwin bench mbes` and `seatwin bench mbes-survey` (seatwin-bench).
#include "tools/seatwin/cmd_bench.h"
#include "tools/seatwin/command.h"

namespace seatwin::tools {

void RegisterMbesCommands(CLI::App& app, CLI::App& /*bench*/, CommandContext& /*ctx*/) {
  CLI::App* mbes = app.add_subcommand("mbes", "Multibeam echosounder studies");
  mbes->require_subcommand(1);
  AddForwardingCommand(*mbes, "sigma-study",
                       "Range-error sigma against grazing angle over a flat seabed (CSV + PNG): measured vs "
                       "reported, with and without quantisation",
                       "seatwin-study", {"mbes", "sigma-study"});
}

}  // namespace seatwin::tools
