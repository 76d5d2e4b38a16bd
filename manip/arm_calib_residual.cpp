#include "manip/arm_calib_residual.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "manip/arm_scene.h"
#include "render/ray_scene.h"
#include "scenes/mesh_builders.h"
#include "sensors/laser/laser_scan.h"

namespace seatwin::manip {

scenes::Scene ArmModelScene(const ArmKinematics& arm, const JointVector& q_arm, const Eigen::Isometry3d& X_FAb,
                            int segments) {
  scenes::Scene scene;
  scene.materials = {scenes::Material{"arm"}};
  const std::vector<Eigen::Isometry3d> X_AbL = arm.SegmentPoses(q_arm);
  int last_segment = -1;
  for (const LinkShape& shape : arm.model().shapes) {
    if (shape.segment != last_segment) scene.objects.push_back({shape.link, 0, {}});
    last_segment = shape.segment;
    scenes::AppendMesh(&scene.objects.back().mesh, ShapeMesh(shape, segments), X_FAb * X_AbL[shape.segment]);
  }
  return scene;
}

std::vector<Eigen::Vector3d> ScanArmInScannerFrame(const optics::LaserScannerConfig& config,
                                                   const optics::LaserScannerOptics& optics,
                                                   const std::vector<optics::StepSheet>& sheets,
                                                   const ScannerArmChains& chains, const ScannerArmTransforms& truth,
                                                   const JointVector& q_arm, const JointVector& q_pan_tilt,
                                                   std::uint64_t seed) {
  const Eigen::Isometry3d X_SAb = chains.CameraPose(truth, q_pan_tilt).inverse();
  const auto scene = render::RayScene::Build(ArmModelScene(chains.arm(), q_arm, X_SAb));
  sensors::laser::ScanOptions options;
  options.seed = seed;
  const sensors::laser::ScanResult scan = sensors::laser::RunScan(
      config, optics, sheets, *scene, [](double) { return Eigen::Isometry3d::Identity(); }, options);
  std::vector<Eigen::Vector3d> points_S;
  for (const sensors::laser::ScanPoint& p : scan.points) {
    if (p.object_id >= 0) points_S.push_back(p.p_W);
  }
  return points_S;
}

ArmScanResidual ArmScanResiduals(const std::vector<Eigen::Vector3d>& points_S, const ScannerArmChains& chains,
                                 const ScannerArmTransforms& calibration, const JointVector& q_arm,
                                 const JointVector& q_pan_tilt) {
  const auto model = render::RayScene::Build(ArmModelScene(chains.arm(), q_arm, Eigen::Isometry3d::Identity()));
  const Eigen::Isometry3d X_AbS = chains.CameraPose(calibration, q_pan_tilt);
  ArmScanResidual out;
  double sum_sq = 0.0;
  for (const Eigen::Vector3d& p_S : points_S) {
    const Eigen::Vector3d p_Ab = X_AbS * p_S;
    const render::ClosestPoint c = model->Closest(p_Ab);
    const double d = c.valid ? c.distance_m : std::numeric_limits<double>::infinity();
    out.p_Ab.push_back(p_Ab);
    out.distance_m.push_back(d);
    sum_sq += d * d;
    out.max_m = std::max(out.max_m, d);
  }
  out.rms_m = points_S.empty() ? 0.0 : std::sqrt(sum_sq / points_S.size());
  return out;
}

}  // namespace seatwin::manip
