// seatwin-study laser-calibrate [--out DIR] [--seed N] [--images DIR] [--json] [--quick] [--threads N]
// [--scenario FILE | --nominal FILE]: the laser scanner's calibration from images (laser_calibrate.h,
// docs/laser.md §9.6). The nominal: a scenario's scanner (--scenario), a description (--nominal), else the
// default scanner (QuickNominalScanner with --quick). Without --images: render the set of a truth scanner
// drawn around the nominal into OUT/images (the truth apart in OUT/truth; with --scenario also that scenario
// with this truth, scenario_truth.yaml, and with the estimate as its belief, scenario_estimate.yaml), then
// calibrate through the same path as --images, from the images alone; OUT/calib holds the estimated
// description and the report (no truth in either), OUT/report.json the report against the truth.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "sim/error.h"
#include "studies/commands.h"
#include "studies/laser_accuracy.h"
#include "studies/laser_calibrate.h"

namespace seatwin::studies {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct CalibrateOptions {
  std::string out = "laser-calibrate";
  std::uint64_t seed = 1;
  std::string images;
  std::string scenario;  ///< --scenario: the nominal is the scanner this scenario carries (ScenarioScanner)
  std::string nominal;   ///< --nominal: the nominal is this description (DescriptionFromFile)
  bool json = false, quick = false;
  bool sensitivity = false;  ///< the miscalibration study (laser_accuracy.h)
  int threads = 0;           ///< 0: the hardware's
  int nees = 0;              ///< > 0: that many seeds from `seed`, each rendered and calibrated (--nees)
};

void WriteFile(const fs::path& p, const std::string& text) { WriteFileAtomically(p, text); }

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// the nominal scanner of the run: the scenario's, the description's, or the default (the quick one with --quick)
optics::LaserScannerConfig Nominal(const CalibrateOptions& o) {
  if (!o.scenario.empty()) return ScenarioScanner(o.scenario);
  if (!o.nominal.empty()) return DescriptionFromFile(o.nominal);
  return o.quick ? QuickNominalScanner() : optics::LaserScannerConfig{};
}

// --nees N: seeds seed … seed + N − 1 rendered into OUT/nees/seed_S and calibrated; the fraction whose NEES of
// the main parameters lies in χ²₁₂'s two-sided 95 % interval (target ≥ 0.90), into OUT/nees.json
void RunNees(const CalibrateOptions& o, int threads) {
  const fs::path out(o.out);
  const optics::LaserScannerConfig nominal = Nominal(o);
  json seeds = json::array();
  int inside = 0;
  json result;
  for (int i = 0; i < o.nees; ++i) {
    const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(i);
    const fs::path images = out / "nees" / ("seed_" + std::to_string(seed));
    const optics::LaserScannerConfig truth = TruthScanner(nominal, seed);
    RenderCalibrationSet(nominal, truth, o.quick ? QuickCalibrationSet() : CalibrationSetSize{}, seed, images, threads);
    const json report = CompareWithTruth(CalibrateFromImages(images, threads).report, nominal, truth);
    WriteFile(images / "report.json", report.dump(2) + "\n");  // each seed's estimate against its truth
    const json& n = report["main_nees"];
    inside += n["inside_95"].get<bool>() ? 1 : 0;
    seeds.push_back({{"seed", seed}, {"nees", n["nees"]}, {"inside_95", n["inside_95"]}});
    // written after every seed (a long run can be read while it goes on)
    result = {{"set", o.quick ? "quick" : "default"},
              {"dof", 12},
              {"interval_95", {4.4038, 23.3367}},
              {"seeds", seeds},
              {"seeds_done", i + 1},
              {"nees_fraction_inside_95", static_cast<double>(inside) / (i + 1)}};
    WriteFile(out / "nees.json", result.dump(2) + "\n");
  }
  if (o.json)
    std::printf("%s\n", result.dump(2).c_str());
  else
    std::printf("nees_fraction_inside_95 %.3f over %d seeds (%s set)\n",
                result["nees_fraction_inside_95"].get<double>(), o.nees, o.quick ? "quick" : "default");
}

void RunLaserCalibrate(const CalibrateOptions& o) {
  const int threads = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  if (o.nees > 0) return RunNees(o, threads);
  const fs::path out(o.out);
  fs::create_directories(out / "calib");
  const optics::LaserScannerConfig nominal = Nominal(o);
  const optics::LaserScannerConfig truth = TruthScanner(nominal, o.seed);
  json timing;
  fs::path images = o.images;
  if (images.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    images = out / "images";
    fs::create_directories(out / "truth");
    timing["render_images"] = RenderCalibrationSet(
        nominal, truth, o.quick ? QuickCalibrationSet() : CalibrationSetSize{}, o.seed, images, threads);
    WriteFile(out / "truth" / "laser_scanner.json", DescriptionToJson(truth));
    timing["render_s"] = Seconds(t0);
  }
  const auto t1 = std::chrono::steady_clock::now();
  const CalibrationFromImages r = CalibrateFromImages(images, threads);
  timing["calibrate_s"] = Seconds(t1);
  timing["calibrate_stages"] = r.timing;
  WriteFile(out / "calib" / "laser_scanner.json", DescriptionToJson(r.estimate));
  WriteFile(out / "calib" / "report.json", r.report.dump(2) + "\n");
  if (o.images.empty() && !o.scenario.empty()) {
    // the vehicle run of this scanner: the scenario with the truth drawn here, triangulated with its truth or
    // with the estimate (seatwin run OUT/truth/scenario_estimate.yaml)
    WriteFile(out / "truth" / "scenario_truth.yaml", ScenarioWithScanner(o.scenario, truth, std::nullopt));
    WriteFile(out / "truth" / "scenario_estimate.yaml",
              ScenarioWithScanner(o.scenario, truth, out / "calib" / "laser_scanner.json"));
  }
  json report = r.report;
  if (o.images.empty()) {
    report = CompareWithTruth(r.report, nominal, truth);
    report["seed"] = o.seed;
    // the accuracy experiments (and the miscalibration study) against the truth (laser_accuracy.h)
    const auto t2 = std::chrono::steady_clock::now();
    report.update(RunAccuracyExperiments(r.estimate, truth, o.seed, threads, o.quick, out / "accuracy"));
    if (o.sensitivity)
      report["sensitivity"] = RunSensitivity(truth, r.report, o.seed, threads, o.quick, out / "accuracy");
    timing["accuracy_s"] = Seconds(t2);
  }
  report["timing"] = timing;
  if (o.images.empty()) WriteFile(out / "report.json", report.dump(2) + "\n");
  if (o.json) {
    std::printf("%s\n", report.dump(2).c_str());
    return;
  }
  for (const auto& [step, s] : report["steps"].items())
    std::printf("step %-18s rms %.4g %s\n", step.c_str(), s["rms"].get<double>(), s["unit"].get<std::string>().c_str());
  if (report.contains("main_within_3_sigma"))
    std::printf("main parameters within 3 sigma of the truth: %s (worst %.2f sigma); NEES %.2f (12 dof)\n",
                report["main_within_3_sigma"].get<bool>() ? "yes" : "no",
                report["main_worst_abs_error_over_sigma"].get<double>(), report["main_nees"]["nees"].get<double>());
  std::printf("estimated description: %s\n", (out / "calib" / "laser_scanner.json").string().c_str());
}

}  // namespace

void RegisterLaserCalibrate(CLI::App& app) {
  auto* cmd = app.add_subcommand("laser-calibrate",
                                 "Laser scanner calibration from images (Palomer Ch.6 §4.1): render a truth "
                                 "scanner's calibration set, or read a lab's (--images), and calibrate from it");
  auto o = std::make_shared<CalibrateOptions>();
  cmd->add_option("--out", o->out, "output directory (images/, truth/, calib/, report.json)");
  cmd->add_option("--seed", o->seed, "seed of the truth scanner and of the image noise");
  cmd->add_option("--images", o->images, "calibrate from this set (manifest.json, nominal.json, PNGs); no rendering")
      ->check(CLI::ExistingDirectory);
  cmd->add_flag("--json", o->json, "print the report as JSON");
  auto* scenario = cmd->add_option("--scenario", o->scenario,
                                   "calibrate the scanner this scenario carries (its sensors.laser_scanner): the "
                                   "estimate loads as its sensors.laser_scanner.description")
                       ->check(CLI::ExistingFile);
  cmd->add_option("--nominal", o->nominal, "calibrate the scanner of this description (JSON/YAML) as the nominal")
      ->check(CLI::ExistingFile)
      ->excludes(scenario);
  cmd->add_flag("--quick", o->quick,
                "a small set (the test's): 7 + 5 boards, 4 + 4 planes of 4 steps, no cones; without --scenario or "
                "--nominal a 960 x 600 camera");
  cmd->add_flag("--sensitivity", o->sensitivity,
                "also the miscalibration study: the prism and wall errors of each parameter off by 1, 3 sigma");
  cmd->add_option("--nees", o->nees,
                  "render and calibrate N seeds from --seed; nees_fraction_inside_95 of the main parameters")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--threads", o->threads, "threads (default: the hardware's; results do not depend on it)")
      ->check(CLI::Range(1, 1024));
  cmd->callback([o]() { RunLaserCalibrate(*o); });
}

}  // namespace seatwin::studies
