// seatwin-bench: the benchmarks of seatwin, kept out of the product (`seatwin bench X …` forwards here).
#include <cstdio>
#include <exception>
#include <string>

#include "bench/benches.h"
#include "sim/error.h"

int main(int argc, char** argv) {
  using namespace seatwin::bench;
  CLI::App app{"seatwin-bench: benchmarks of seatwin (ratios against baselines measured in the same run)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("seatwin-bench ") + SEATWIN_VERSION);
  BenchContext ctx;
  RegisterRaysBench(app, ctx);
  RegisterMbesBench(app, ctx);
  RegisterLaserBench(app, ctx);
  RegisterPicpBench(app, ctx);
  RegisterVehicleBench(app, ctx);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;  // command-line errors are bad input
  } catch (const seatwin::sim::InputError& e) {
    std::fprintf(stderr, "seatwin-bench: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "seatwin-bench: internal error: %s\n", e.what());
    return 3;
  }
  return ctx.exit_code;
}
