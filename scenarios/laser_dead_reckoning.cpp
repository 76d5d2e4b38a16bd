#include "scenarios/laser_dead_reckoning.h"

#include <algorithm>
#include <tuple>
#include <unordered_map>

#include "eval/metrics.h"
#include "optics/stripe_cloud.h"
#include "scenarios/laser_offline.h"
#include "sim/dataset.h"
#include "sim/error.h"
#include "sim/ply.h"
#include "sim/pose.h"
#include "sim/sensor_streams.h"
#include "slam/dr_ekf.h"

namespace seatwin::scenarios {

namespace fs = std::filesystem;

namespace {

// a navigation stream of the run, or nothing when the run has none
template <class F>
auto ReadIfPresent(const fs::path& run_dir, const std::string& rel, const F& parse) {
  const fs::path p = run_dir / rel;
  return fs::exists(p) ? parse(sim::ReadFile(p), p.string()) : decltype(parse(std::string(), std::string())){};
}

// the DR filter as the estimators configure it (scenarios/online_estimator.cpp: from the launch point)
slam::DeadReckoningEkf MakeFilter(const sim::NominalCalibration& calib) {
  slam::DrConfig c = slam::DrConfigFromCalibration(calib);
  c.initial_xy_m = calib.initial_position_W_m.head<2>();
  c.initial_sigma_xy_m = calib.initial_position_sigma_m;
  if (const std::string problem = c.Validate(); !problem.empty())
    throw sim::InputError(sim::FileLocation{"calib/nominal.json"}, "dead-reckoning configuration: " + problem);
  return slam::DeadReckoningEkf(c);
}

// DR poses at the laser images: navigation records and image stamps in merge order (t, kind, index)
std::vector<sim::TrajectorySample> PosesAtImages(const sim::NominalCalibration& calib, const sim::Dataset& nav,
                                                 const std::vector<sim::LaserStripes>& images) {
  using Key = std::tuple<sim::TimeNs, int, std::size_t>;
  std::vector<Key> order;
  for (std::size_t i = 0; i < nav.ahrs.size(); ++i) order.emplace_back(nav.ahrs[i].t_ns, 0, i);
  for (std::size_t i = 0; i < nav.depth.size(); ++i) order.emplace_back(nav.depth[i].t_ns, 1, i);
  for (std::size_t i = 0; i < nav.dvl.size(); ++i) order.emplace_back(nav.dvl[i].t_ns, 2, i);
  for (std::size_t i = 0; i < images.size(); ++i) order.emplace_back(images[i].t_ns, 6, i);
  std::sort(order.begin(), order.end());
  slam::DeadReckoningEkf dr = MakeFilter(calib);
  std::vector<sim::TrajectorySample> out;
  for (const auto& [t, kind, i] : order) {
    if (kind == 0) dr.Update(nav.ahrs[i]);  // (auto-initialises)
    if (!dr.initialized()) continue;
    if (kind == 1) dr.Update(nav.depth[i]);
    if (kind == 2) dr.Update(nav.dvl[i]);
    if (kind == 6) {
      slam::DeadReckoningEkf at = dr;  // a copy predicted to the image: the filter sees navigation only
      at.PredictTo(t);
      sim::TrajectorySample s;
      s.t_ns = t;
      s.X_WB = at.pose();
      out.push_back(s);
    }
  }
  return out;
}

}  // namespace

LaserDeadReckoning RunLaserDeadReckoning(const fs::path& run_dir) {
  LaserDeadReckoning out;
  if (!fs::exists(run_dir / kLaserStripesFile)) return out;
  const fs::path nominal = run_dir / "calib/nominal.json";
  const sim::NominalCalibration calib = sim::NominalCalibrationFromJson(sim::ReadFile(nominal), nominal.string());
  sim::Dataset nav;
  nav.ahrs = ReadIfPresent(run_dir, "sensors/ahrs/ahrs.csv", sim::AhrsFromCsv);
  nav.depth = ReadIfPresent(run_dir, "sensors/depth/depth.csv", sim::DepthFromCsv);
  nav.dvl = ReadIfPresent(run_dir, "sensors/dvl/dvl.csv", sim::DvlFromCsv);
  const fs::path stripes = run_dir / kLaserStripesFile;
  const std::vector<sim::LaserStripes> images = sim::LaserStripesFromBinary(sim::ReadFile(stripes), stripes.string());
  out.dr = PosesAtImages(calib, nav, images);
  // the clouds as written, each point with the DR pose of its image
  std::unordered_map<std::int64_t, sim::PoseVec> X_WC_by_image;
  const sim::PoseVec X_BS = calib.X_BS.count("laser_scanner") ? calib.X_BS.at("laser_scanner") : sim::PoseVec::Zero();
  std::unordered_map<sim::TimeNs, std::uint64_t> image_at;
  for (const sim::LaserStripes& s : images) image_at[s.t_ns] = s.image_index;
  for (const sim::TrajectorySample& x : out.dr)
    X_WC_by_image[static_cast<std::int64_t>(image_at.at(x.t_ns))] = sim::Compound(x.X_WB, X_BS);
  // the clouds in scan order (a folder's listing order is the file system's: sorted, so the map's bytes are not)
  std::vector<std::pair<int, fs::path>> clouds;
  for (const auto& e : fs::directory_iterator(run_dir / kLaserScansDir)) {
    const std::string stem = e.path().stem().string();  // scan_NNNNNN
    if (e.path().extension() == ".ply" && stem.rfind("scan_", 0) == 0 && stem.size() > 5 &&
        stem.find_first_not_of("0123456789", 5) == std::string::npos)
      clouds.emplace_back(std::stoi(stem.substr(5)), e.path());
  }
  std::sort(clouds.begin(), clouds.end());
  for (const auto& [scan, path] : clouds) {
    const sim::PlyTable t = sim::PlyFromBinary(sim::ReadFile(path), path.string());
    const auto *x = t.Float("x"), *y = t.Float("y"), *z = t.Float("z");
    const auto* image = t.Int("image");
    if (!x || !y || !z || !image)
      throw sim::InputError(sim::FileLocation{path.string()}, "columns x y z image", "the scan cloud's", "others");
    for (std::size_t n = 0; n < t.rows(); ++n) {
      const auto X = X_WC_by_image.find((*image)[n]);
      if (X == X_WC_by_image.end()) continue;  // before the filter's initialisation
      out.dr_map.p_W.push_back(sim::ToIsometry(X->second) * Eigen::Vector3d((*x)[n], (*y)[n], (*z)[n]));
      out.dr_map.submap_id.push_back(scan);
    }
  }
  return out;
}

void EvaluateLaserDeadReckoning(const sim::RunDirectory& run, const std::vector<sim::TrajectorySample>& truth,
                                const render::RayScene* scene, int threads, std::vector<std::string>* streams,
                                std::map<std::string, double>* metrics) {
  const LaserDeadReckoning dr = RunLaserDeadReckoning(run.partial_dir());
  if (dr.dr.empty()) return;
  run.WriteText("est/dr.tum", sim::TrajectoryToTum(dr.dr));
  streams->push_back("est/dr.tum");
  eval::TrajectoryMetrics("dr", dr.dr, truth, metrics);
  eval::MapMetrics("dr", dr.dr_map, scene, /*bathymetric=*/false, eval::Workers(threads), run, metrics);
  streams->push_back("est/dr_map.ply");
}

}  // namespace seatwin::scenarios
