// seatwin-study cone-study [--out DIR]: the cone-limit study (cone_study.h) written as CSV files, a
// summary cone_study.json and the figures (plot_study.py cone).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/error.h"
#include "studies/commands.h"
#include "studies/cone_study.h"
#include "studies/plot.h"

namespace seatwin::studies {
namespace {

namespace fs = std::filesystem;

nlohmann::json FitJson(const StudyFit& f) {
  return {{"gamma_deg", f.gamma_deg},
          {"aperture_deg", f.aperture_deg},
          {"parameter", f.parameter},
          {"plane_worst_mm", f.plane_worst_mm},
          {"plane_rms_mm", f.plane_rms_mm},
          {"cone_worst_mm", f.cone_worst_mm},
          {"cone_rms_mm", f.cone_rms_mm},
          {"cone_cost_mm2", f.cone_cost_mm2},
          {"cone_degenerate", f.cone_degenerate},
          {"rays", f.rays},
          {"cone_sampson_worst_mm", f.cone_sampson_worst_mm},
          {"cone_converged", f.cone_converged},
          {"cone_iterations", f.cone_iterations},
          {"concurrent_cone_worst_mm", f.concurrent_cone_worst_mm},
          {"source_to_port_mm", f.source_to_port_m * 1e3},
          {"apex_spread_mm", f.apex_spread_mm},
          {"line_miss_max_m", f.line_miss_max_m},
          {"law_coefficient", f.law_coefficient}};
}

std::ofstream OpenCsv(const fs::path& path) {
  std::ofstream os(path);
  if (!os) throw sim::InputError(sim::FileLocation{path.string()}, "cannot write " + path.string());
  return os;
}

void WriteFitsCsv(const fs::path& path, const std::string& first, const std::vector<StudyFit>& fits,
                  double StudyFit::*key) {
  std::ofstream os = OpenCsv(path);
  os << first << ",plane_worst_mm,plane_rms_mm,cone_worst_mm,cone_rms_mm,cone_cost_mm2,cone_degenerate,rays,"
     << "cone_sampson_worst_mm,cone_converged,cone_iterations,concurrent_cone_worst_mm,source_to_port_mm,"
     << "apex_spread_mm,law_coefficient\n";
  for (const auto& f : fits)
    os << f.*key << "," << f.plane_worst_mm << "," << f.plane_rms_mm << "," << f.cone_worst_mm << "," << f.cone_rms_mm
       << "," << f.cone_cost_mm2 << "," << (f.cone_degenerate ? 1 : 0) << "," << f.rays << ","
       << f.cone_sampson_worst_mm << "," << (f.cone_converged ? 1 : 0) << "," << f.cone_iterations << ","
       << f.concurrent_cone_worst_mm << "," << f.source_to_port_m * 1e3 << "," << f.apex_spread_mm << ","
       << f.law_coefficient << "\n";
}

void WriteCsvs(const fs::path& dir, const ConeStudy& s) {
  WriteFitsCsv(dir / "cone_study_a.csv", "gamma_deg", s.a, &StudyFit::gamma_deg);
  std::ofstream os = OpenCsv(dir / "cone_study_b.csv");
  os << "gamma_deg,alpha_deg,u_m,v_m,valid\n";
  for (const auto& p : s.b)
    os << p.gamma_deg << "," << p.alpha_deg << "," << p.u_m << "," << p.v_m << "," << (p.valid ? 1 : 0) << "\n";
  WriteFitsCsv(dir / "cone_study_c.csv", "aperture_deg", s.c, &StudyFit::aperture_deg);
  WriteFitsCsv(dir / "cone_study_d_thickness.csv", "thickness_m", s.d_thickness, &StudyFit::parameter);
  WriteFitsCsv(dir / "cone_study_d_glass.csv", "glass_index", s.d_glass, &StudyFit::parameter);
  WriteFitsCsv(dir / "cone_study_d_water.csv", "water_index", s.d_water, &StudyFit::parameter);
  WriteFitsCsv(dir / "cone_study_d_port_gap.csv", "port_gap_m", s.d_port_gap, &StudyFit::parameter);
}

// the summary of (a): worst errors, trend, convergence and the control
struct PartA {
  double plane_worst = 0.0, cone_worst = 0.0, control_worst = 0.0;
  bool cone_below = true, all_converged = true;
};

PartA SummariseA(const ConeStudy& s) {
  PartA a;
  for (const auto& f : s.a) {
    a.plane_worst = std::max(a.plane_worst, f.plane_worst_mm);
    a.cone_worst = std::max(a.cone_worst, f.cone_worst_mm);
    if (f.gamma_deg > 5.0 && !(f.cone_worst_mm < f.plane_worst_mm)) a.cone_below = false;
    a.all_converged = a.all_converged && (f.cone_degenerate || f.cone_converged);
    a.control_worst = std::max(a.control_worst, f.concurrent_cone_worst_mm);
  }
  return a;
}

// (c): the aperture where the cost first exceeds 10× its value at the thesis's 55°, and monotonicity
nlohmann::json SummariseC(const ConeStudy& s, double* ten_x_out) {
  double cost55 = 0.0, ten_x = 0.0;
  bool monotonic = true;
  for (size_t i = 0; i < s.c.size(); ++i) {
    if (std::abs(s.c[i].aperture_deg - 55.0) < 1e-9) cost55 = s.c[i].cone_cost_mm2;
    if (i > 0 && s.c[i].cone_cost_mm2 <= s.c[i - 1].cone_cost_mm2) monotonic = false;
  }
  for (const auto& f : s.c)
    if (ten_x == 0.0 && cost55 > 0.0 && f.aperture_deg > 55.0 && f.cone_cost_mm2 > 10.0 * cost55)
      ten_x = f.aperture_deg;
  *ten_x_out = ten_x;
  nlohmann::json c = {{"knee_aperture_deg", s.c_knee_aperture_deg},
                      {"steepest_rise_aperture_deg", s.c_steepest_aperture_deg},
                      {"cost_10x_of_55deg_aperture_deg", ten_x},
                      {"monotonic", monotonic},
                      {"thesis", {{"knee_aperture_deg", 80.0}}}};
  for (const auto& f : s.c) c["fits"].push_back(FitJson(f));
  return c;
}

nlohmann::json SummaryJson(const ConeStudy& s, const ConeStudyOptions& options, const PartA& a, double* ten_x) {
  nlohmann::json j;
  j["geometry"] = s.geometry;
  j["a"] = {{"plane_worst_mm", a.plane_worst},
            {"cone_worst_mm", a.cone_worst},
            {"cone_below_plane_above_5deg", a.cone_below},
            {"cone_slope_mm_per_deg", s.a_cone_slope_mm_per_deg},
            {"cone_growth_ratio_max_over_5deg", s.a_cone_growth_ratio},
            {"cone_grows_with_incidence", s.a_cone_growth_ratio > 1.5},
            {"all_cone_fits_converged", a.all_converged},
            {"concurrent_control_worst_mm", a.control_worst},
            {"law_coefficient_min", s.law_coefficient_min},
            {"law_coefficient_max", s.law_coefficient_max},
            {"law",
             "cone_worst_mm = law_coefficient_fit * apex_spread_mm * sin(gamma): the expected behaviour of the "
             "exact flat-port model, replacing the thesis's 'the cone error does not grow with incidence'"},
            {"law_coefficient_fit", s.law_coefficient_fit},
            {"law_fit_gamma_range_deg", {options.law_fit_gamma_min_deg, options.law_fit_gamma_max_deg}},
            {"law_fit_points", s.law_fit_points},
            {"law_fit_worst_rel_residual", s.law_fit_worst_rel_residual},
            {"worst_errors_are_of",
             "least-squares fits (cone: sum of squared Sampson distances; plane: total least "
             "squares), not minimax fits"},
            {"cone_trend_explanation",
             "the refracted rays all cross the port-normal line through the virtual source, at heights spread "
             "over apex_spread_mm; a cone needs one apex, and its worst error is law_coefficient * apex_spread_mm * "
             "sin(incidence), so it grows linearly with incidence; with the same directions from one point (control) "
             "the cone is exact to rounding. The thesis's flat 0.19 mm is not reproduced by the exact model."},
            {"plane_at_max_incidence_mm", s.a.back().plane_worst_mm},
            {"cone_at_max_incidence_mm", s.a.back().cone_worst_mm},
            {"thesis", {{"plane_worst_mm", 0.85}, {"cone_worst_mm", 0.19}}}};
  for (const auto& f : s.a) j["a"]["fits"].push_back(FitJson(f));
  j["b"] = {{"rays", options.b_rays},
            {"aperture_deg", options.b_aperture_deg},
            {"plane_distance_m", options.b_plane_distance_m},
            {"points", s.b.size()}};
  j["c"] = SummariseC(s, ten_x);
  for (const auto& f : s.d_thickness) j["d"]["thickness"].push_back(FitJson(f));
  for (const auto& f : s.d_glass) j["d"]["glass_index"].push_back(FitJson(f));
  for (const auto& f : s.d_water) j["d"]["water_index"].push_back(FitJson(f));
  for (const auto& f : s.d_port_gap) j["d"]["port_gap"].push_back(FitJson(f));
  return j;
}

void RunConeStudyCommand(const std::string& out_dir) {
  fs::create_directories(out_dir);
  const fs::path dir(out_dir);
  const optics::LaserScannerConfig config;
  const ConeStudyOptions options;
  const ConeStudy s = RunConeStudy(config, options);
  WriteCsvs(dir, s);
  const PartA a = SummariseA(s);
  double ten_x = 0.0;
  const nlohmann::json j = SummaryJson(s, options, a, &ten_x);
  std::ofstream(dir / "cone_study.json") << j.dump(2) << "\n";
  WarnIfNotPlotted(PlotStudy("cone", dir));
  std::printf("cone study written to %s\n", out_dir.c_str());
  std::printf(
      "(a) worst plane %.3f mm, worst cone %.3f mm (thesis 0.85 / 0.19; least-squares fits); cone %.4f mm/deg, "
      "x%.1f from 5 to %.0f deg; control (rays from one point) %.1e mm\n",
      a.plane_worst, a.cone_worst, s.a_cone_slope_mm_per_deg, s.a_cone_growth_ratio, s.a.back().gamma_deg,
      a.control_worst);
  std::printf(
      "law: cone worst = k * apex spread * sin(gamma) (it grows with incidence; the thesis's 'does not grow' is not "
      "the exact model's behaviour): k fitted over %g-%g deg = %.4f (worst relative residual %.1f %%), per point "
      "%.4f-%.4f over (a) and (d)\n",
      options.law_fit_gamma_min_deg, options.law_fit_gamma_max_deg, s.law_coefficient_fit,
      100.0 * s.law_fit_worst_rel_residual, s.law_coefficient_min, s.law_coefficient_max);
  std::printf("(c) knee %.0f deg, steepest rise at %.1f deg, 10x the 55-deg cost at %.0f deg (thesis ~80)\n",
              s.c_knee_aperture_deg, s.c_steepest_aperture_deg, ten_x);
}

}  // namespace

void RegisterConeStudy(CLI::App& app) {
  auto* study = app.add_subcommand("cone-study",
                                   "Plane vs elliptical-cone limits of the refracted laser sheet "
                                   "(Palomer Ch.7 §7.2.1, Figs 7.5-7.7)");
  auto out = std::make_shared<std::string>("cone-study");
  study->add_option("--out", *out, "output directory (CSV, PNG, cone_study.json)");
  study->callback([out]() { RunConeStudyCommand(*out); });
}

}  // namespace seatwin::studies
