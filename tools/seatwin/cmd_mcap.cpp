// Commands: export mcap, import mcap (and the bag of `run --mcap`).
#include "tools/seatwin/cmd_mcap.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mcap/export.h"
#include "mcap/import.h"
#include "sim/byte_sink.h"
#include "sim/error.h"

namespace seatwin::tools {

void WriteRunMcap(const std::filesystem::path& partial_run_dir) {
  const std::filesystem::path bag = partial_run_dir / "run.mcap";
  sim::FileSink sink(bag);
  mcap::ExportRun(partial_run_dir, &sink, mcap::WriterOptions{});
  sink.Close();
  sim::WriteFileAtomically(mcap::TopicsPathFor(bag), mcap::TopicsYaml());
}

namespace {

// --geodetic-origin LAT,LON[,ALT] of export and import
CLI::Option* AddOriginOption(CLI::App* app, std::vector<double>* origin, const std::string& what) {
  return app->add_option("--geodetic-origin", *origin, "LAT,LON[,ALT]: W's origin on WGS-84 (deg, deg, m) " + what)
      ->delimiter(',')
      ->expected(2, 3);
}

mcap::GeodeticOrigin ParseOrigin(const std::vector<double>& v) {
  if (v.size() < 2) return {};
  const mcap::GeodeticOrigin origin{v[0], v[1], v.size() > 2 ? v[2] : 0.0};
  if (!(std::abs(origin.latitude_deg) <= 89.0) || !(std::abs(origin.longitude_deg) <= 180.0))
    throw sim::InputError(sim::FileLocation{}, "--geodetic-origin",
                          "a latitude within ±89° and a longitude within ±180°",
                          std::to_string(origin.latitude_deg) + "," + std::to_string(origin.longitude_deg));
  return origin;
}

void RegisterImport(CLI::App& app) {
  struct ImportArgs {
    std::string bag, config, out;
    std::vector<double> origin;
    bool overwrite = false;
  };
  auto args = std::make_shared<ImportArgs>();
  CLI::App* imp = app.add_subcommand("import", "Import a recording from another format as a seatwin dataset");
  imp->require_subcommand(1);
  CLI::App* mcap = imp->add_subcommand("mcap", "A ROS 2 MCAP bag as a dataset for seatwin slam (docs/mcap.md)");
  mcap->add_option("bag", args->bag, "The ROS 2 MCAP bag")->required();
  mcap->add_option("--config", args->config, "TOPICS.yaml: which topic holds which sensor (default: seatwin's)");
  mcap->add_option("--out", args->out, "The dataset directory to create (the rule of seatwin run --out)")->required();
  mcap->add_flag("--overwrite", args->overwrite, "Replace a previous seatwin dataset at --out (never anything else)");
  AddOriginOption(mcap, &args->origin, "that /gps is turned back with (default: the topic map's, else 0,0,0)");
  mcap->callback([args] {
    std::optional<mcap::GeodeticOrigin> origin;
    if (!args->origin.empty()) origin = ParseOrigin(args->origin);
    const auto s = mcap::ImportMcap(args->bag, args->config, args->out, args->overwrite, SEATWIN_VERSION, origin);
    std::printf("imported %zu dvl, %zu ahrs, %zu depth, %zu usbl, %zu pings, %zu gps, %zu laser records into %s\n",
                s.dvl, s.ahrs, s.depth, s.usbl, s.pings, s.gps, s.laser, args->out.c_str());
  });
}

}  // namespace

void RegisterMcapCommands(CLI::App& app, CommandContext& /*ctx*/) {
  RegisterImport(app);
  struct ExportArgs {
    std::string run_dir, out, compression = "none";
    std::vector<double> origin;
    bool overwrite = false;
  };
  auto args = std::make_shared<ExportArgs>();
  CLI::App* exp = app.add_subcommand("export", "Export a run directory to another format");
  exp->require_subcommand(1);
  CLI::App* mcap = exp->add_subcommand("mcap", "A run directory as a ROS 2 MCAP bag (topics: docs/mcap.md)");
  mcap->add_option("run_dir", args->run_dir, "A run directory")->required();
  mcap->add_option("--out", args->out, "The bag to write (BAG.mcap; BAG.topics.yaml is written beside it)")->required();
  mcap->add_option("--compression", args->compression, "Chunk compression: none (default), zstd or lz4");
  mcap->add_flag("--overwrite", args->overwrite, "Replace an existing file at --out");
  AddOriginOption(mcap, &args->origin, "for /gps (default 0,0,0)");
  mcap->footer(
      "--out: an existing file is never replaced without --overwrite, a folder never; the bag is written to\n"
      "BAG.mcap.tmp and renamed when complete (an error leaves nothing); it may not lie inside RUN_DIR.");
  mcap->callback([args] {
    mcap::WriterOptions options;
    options.compression = mcap::ParseCompression(args->compression);
    const mcap::GeodeticOrigin origin = ParseOrigin(args->origin);
    const auto summary = mcap::ExportRunToFile(args->run_dir, args->out, options, args->overwrite, origin);
    std::printf("%llu messages on %zu topics written to %s\n", static_cast<unsigned long long>(summary.messages),
                summary.channels, args->out.c_str());
  });
}

}  // namespace seatwin::tools
