// The miscalibration study (laser_accuracy.h, RunSensitivity): the truth's noise-free scans triangulated by
// the truth perturbed one parameter (group) at a time; what each error costs on the prism and the wall.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>

#include "optics/calib_camera_viewport.h"
#include "sim/error.h"
#include "sim/parallel_for.h"
#include "studies/laser_accuracy.h"
#include "studies/plot.h"

namespace seatwin::studies {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using Apply = std::function<void(optics::LaserScannerConfig*, double)>;

// one perturbation: `apply(config, amount)`
struct Perturbation {
  std::string name, kind;  ///< kind: "1sigma", "3sigma", "fixed"
  double amount = 0.0;
  std::string unit;
  Apply apply;
};

// the port's normal tilted by (du, dv) in its tilt parameters about itself (optics::PortTilt's basis)
void TiltPort(optics::PortConfig* port, double du, double dv) {
  const Eigen::Vector3d n0 = port->normal.normalized();
  Eigen::Vector3d e1, e2;
  optics::PortTiltBasis(n0, &e1, &e2);
  port->normal = (n0 + du * e1 + dv * e2).normalized();
}

// the report's parameters this study can apply, by name
std::map<std::string, Apply> Appliers() {
  using C = optics::LaserScannerConfig;
  std::map<std::string, Apply> a;
  a["camera.fx_px"] = [](C* c, double x) { c->camera.fx_px += x; };
  a["camera.fy_px"] = [](C* c, double x) { c->camera.fy_px += x; };
  a["camera.cx_px"] = [](C* c, double x) { c->camera.cx_px += x; };
  a["camera.cy_px"] = [](C* c, double x) { c->camera.cy_px += x; };
  a["camera.k1"] = [](C* c, double x) { c->camera.k1 += x; };
  a["camera.k2"] = [](C* c, double x) { c->camera.k2 += x; };
  a["camera_port.tilt_u_rad"] = [](C* c, double x) { TiltPort(&c->camera_port, x, 0.0); };
  a["camera_port.tilt_v_rad"] = [](C* c, double x) { TiltPort(&c->camera_port, 0.0, x); };
  a["camera_port.inner_offset_m"] = [](C* c, double x) { c->camera_port.inner_offset_m += x; };
  a["laser_port.tilt_u_rad"] = [](C* c, double x) { TiltPort(&c->laser_port, x, 0.0); };
  a["laser_port.tilt_v_rad"] = [](C* c, double x) { TiltPort(&c->laser_port, 0.0, x); };
  a["laser_port.inner_offset_m"] = [](C* c, double x) { c->laser_port.inner_offset_m += x; };
  a["mirror.rho_rad"] = [](C* c, double x) { c->mirror.step_deg += x / kDeg; };
  a["laser.t_x_m"] = [](C* c, double x) { c->laser.X_CL.translation_m.x() += x; };
  a["laser.t_y_m"] = [](C* c, double x) { c->laser.X_CL.translation_m.y() += x; };
  a["laser.t_z_m"] = [](C* c, double x) { c->laser.X_CL.translation_m.z() += x; };
  return a;
}

std::vector<Perturbation> Perturbations(const json& calibration_report, const optics::LaserScannerConfig& truth) {
  using C = optics::LaserScannerConfig;
  std::vector<Perturbation> out;
  const std::map<std::string, Apply> appliers = Appliers();
  if (calibration_report.contains("parameters"))
    for (const json& p : calibration_report["parameters"]) {
      const std::string name = p["name"].get<std::string>();
      const auto it = appliers.find(name);
      if (it == appliers.end()) continue;
      const double sigma = p["sigma"].get<double>();
      const std::string unit = p["unit"].get<std::string>();
      out.push_back({name, "1sigma", sigma, unit, it->second});
      out.push_back({name, "3sigma", 3.0 * sigma, unit, it->second});
    }
  const auto fixed = [&](const std::string& name, double amount, const std::string& unit, Apply f) {
    out.push_back({name, "fixed", amount, unit, std::move(f)});
  };
  fixed("camera_port.tilt_u_rad", 0.1 * kDeg, "rad", appliers.at("camera_port.tilt_u_rad"));
  fixed("camera_port.inner_offset_m", 0.5e-3, "m", appliers.at("camera_port.inner_offset_m"));
  for (double deg : {0.1, 0.5, 1.0}) {
    fixed("laser_port.tilt_u_rad", deg * kDeg, "rad", appliers.at("laser_port.tilt_u_rad"));
    fixed("laser_port.tilt_v_rad", deg * kDeg, "rad", appliers.at("laser_port.tilt_v_rad"));
  }
  fixed("laser_port.inner_offset_m", 0.5e-3, "m", appliers.at("laser_port.inner_offset_m"));
  fixed("camera.fx_px", 0.01 * truth.camera.fx_px, "px", appliers.at("camera.fx_px"));
  fixed("camera.k1", 0.01, "1", appliers.at("camera.k1"));
  fixed("laser.t_x_m", 0.5e-3, "m", appliers.at("laser.t_x_m"));
  fixed("glass_index", 0.01, "1", [](C* c, double x) {
    c->camera_port.glass_index += x;
    c->laser_port.glass_index += x;
  });
  fixed("water_index", 0.01, "1", [](C* c, double x) { c->water_index += x; });
  fixed("mirror.X_CM.roll_deg", 0.1, "deg", [](C* c, double x) { c->mirror.X_CM.rpy_deg.x() += x; });
  return out;
}

// one perturbation's figures: prism mean |errors| and the water wall per range (cones, no noise)
struct SensitivityRow {
  json prism;
  std::vector<Flatness> wall;
  double wall_worst_max_mm = 0.0;
};

SensitivityRow Evaluate(const optics::LaserScannerConfig& description, const AccuracyScans& scans,
                        const AccuracyOptions& o) {
  SensitivityRow r;
  const AccuracyFigures f = MeasureAccuracy(description, "cone", scans, o, false);
  r.prism = PrismSummary(f.prism);
  r.wall = f.wall_water;
  for (const Flatness& w : r.wall) r.wall_worst_max_mm = std::max(r.wall_worst_max_mm, w.max_abs_m * 1e3);
  return r;
}

std::ofstream OpenCsv(const fs::path& p) {
  std::ofstream os(p);
  if (!os) throw sim::InputError(sim::FileLocation{p.string()}, "cannot write " + p.string());
  return os;
}

void WriteSensitivityCsv(const fs::path& dir, const json& ranked, const std::vector<double>& ranges) {
  std::ofstream t = OpenCsv(dir / "sensitivity.csv");
  t << "rank,wall_worst_max_mm,edge_mean_mm,angle_mean_deg\n";
  std::ofstream w = OpenCsv(dir / "sensitivity_wall.csv");
  w << "rank,range_m,max_abs_mm,mean_abs_mm\n";
  std::ofstream n = OpenCsv(dir / "sensitivity_names.txt");
  for (std::size_t i = 0; i < ranked.size(); ++i) {
    const json& r = ranked[i];
    t << i << "," << r["wall_worst_max_mm"].get<double>() << "," << r["prism"]["edge_mean_mm"].get<double>() << ","
      << r["prism"]["angle_mean_deg"].get<double>() << "\n";
    n << r["name"].get<std::string>() << " " << r["kind"].get<std::string>() << " " << r["amount"].get<double>() << " "
      << r["unit"].get<std::string>() << "\n";
    for (std::size_t k = 0; k < ranges.size(); ++k)
      w << i << "," << ranges[k] << "," << r["wall_water"][k]["max_abs_mm"].get<double>() << ","
        << r["wall_water"][k]["mean_abs_mm"].get<double>() << "\n";
  }
}

}  // namespace

json RunSensitivity(const optics::LaserScannerConfig& truth, const json& calibration_report, std::uint64_t seed,
                    int threads, bool quick, const fs::path& out_dir) {
  AccuracyOptions o = DefaultAccuracyOptions(quick, seed, threads);
  o.grid.stride = std::max(o.grid.stride, 32);  // the sheets are refitted per perturbation
  optics::LaserScannerConfig clean = truth;
  clean.imaging.noise = false;
  clean.triangulation.cone_family.reset();
  const AccuracyScans scans = RenderAccuracyScans(clean, o);
  std::vector<Perturbation> perts = Perturbations(calibration_report, truth);
  perts.insert(perts.begin(), Perturbation{"none", "baseline", 0.0, "", [](optics::LaserScannerConfig*, double) {}});
  std::vector<SensitivityRow> rows(perts.size());
  AccuracyOptions inner = o;
  inner.threads = 1;
  sim::ParallelFor(threads, perts.size(), 1, [&](int, std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      optics::LaserScannerConfig c = clean;
      perts[i].apply(&c, perts[i].amount);
      rows[i] = Evaluate(c, scans, inner);
    }
  });
  json ranked = json::array();
  for (std::size_t i = 0; i < perts.size(); ++i)
    ranked.push_back(
        {{"name", perts[i].name},
         {"kind", perts[i].kind},
         {"amount", perts[i].amount},
         {"unit", perts[i].unit},
         {"prism",
          {{"edge_mean_mm", rows[i].prism["edge_mean_mm"]}, {"angle_mean_deg", rows[i].prism["angle_mean_deg"]}}},
         {"wall_worst_max_mm", rows[i].wall_worst_max_mm},
         {"wall_water", FlatnessSummary(rows[i].wall, o.wall_ranges_m)}});
  std::stable_sort(ranked.begin(), ranked.end(), [](const json& a, const json& b) {
    return a["wall_worst_max_mm"].get<double>() > b["wall_worst_max_mm"].get<double>();
  });
  json out = {{"ranked", ranked}, {"step_stride", o.grid.stride}, {"noise", false}, {"method", "cone"}};
  if (!out_dir.empty()) {
    fs::create_directories(out_dir);
    WriteSensitivityCsv(out_dir, ranked, o.wall_ranges_m);
    const std::string warning = PlotStudy("laser-sensitivity", out_dir);
    if (!warning.empty()) out["plot_warning"] = warning;
  }
  return out;
}

}  // namespace seatwin::studies
