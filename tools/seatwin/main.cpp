// seatwin: the command-line entry point. Each command family registers itself (see command.h).
#include <cstdio>
#include <exception>

#include "sim/error.h"
#include "tools/seatwin/command.h"

int main(int argc, char** argv) {
  using namespace seatwin::tools;
  CLI::App app{"seatwin: ray-traced underwater sensor simulator and digital twin"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("seatwin ") + SEATWIN_VERSION);
  CLI::App* bench = app.add_subcommand("bench", "Run a benchmark (ratios against baselines measured in the same run)");
  bench->require_subcommand(1);
  CommandContext ctx;
  RegisterRunCommands(app, *bench, ctx);
  RegisterSceneCommands(app, *bench, ctx);
  RegisterLaserCommands(app, *bench, ctx);
  RegisterSlamCommands(app, *bench, ctx);
  RegisterMbesCommands(app, *bench, ctx);
  RegisterVehicleCommands(app, *bench, ctx);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;  // command-line errors are bad input
  } catch (const seatwin::sim::InputError& e) {
    std::fprintf(stderr, "seatwin: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "seatwin: internal error: %s\n", e.what());
    return 3;
  }
  return ctx.exit_code;
}
