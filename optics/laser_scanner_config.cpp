#include "optics/laser_scanner_config.h"

#include <cmath>
#include <sstream>

#include "sim/error.h"
#include "sim/pose.h"

namespace seatwin::optics {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string Num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void CheckPort(const PortConfig& p, const std::string& key) {
  if (!(p.normal.norm() > 1e-9)) throw sim::InputError({}, key + ".normal", "a non-zero vector", "a zero vector");
}

// a family covers the scan's steps (a Chebyshev series does not extrapolate) with 10 × (D + 1) coefficients
void CheckConeFamily(const ConeFamilyConfig& f, const ScanConfig& scan, const std::string& key) {
  if (!(f.step_end > f.step_begin))
    throw sim::InputError({}, key + ".step_end", "> step_begin (" + Num(f.step_begin) + ")", Num(f.step_end));
  const size_t n = 10 * static_cast<size_t>(f.degree + 1);
  if (f.coefficients.size() != n)
    throw sim::InputError({}, key + ".coefficients", std::to_string(n) + " numbers (10 × (degree + 1))",
                          std::to_string(f.coefficients.size()));
  if (scan.step_begin < f.step_begin || scan.step_end > f.step_end)
    throw sim::InputError({}, key + ".step_begin",
                          "a range covering the scan's steps [" + Num(scan.step_begin) + ", " + Num(scan.step_end) +
                              "]",
                          "[" + Num(f.step_begin) + ", " + Num(f.step_end) + "]");
}

}  // namespace

PinholeIntrinsics PinholeConfig::ToIntrinsics() const {
  return {.width_px = width_px,
          .height_px = height_px,
          .fx_px = fx_px,
          .fy_px = fy_px,
          .cx_px = cx_px,
          .cy_px = cy_px,
          .k1 = k1,
          .k2 = k2,
          .k3 = k3,
          .p1 = p1,
          .p2 = p2};
}

void LaserScannerConfig::Validate(const std::string& key_prefix) const {
  const std::string k = key_prefix + ".";
  CheckPort(camera_port, k + "camera_port");
  CheckPort(laser_port, k + "laser_port");
  if (!(laser.aperture_end_deg > laser.aperture_begin_deg))
    throw sim::InputError({}, k + "laser.aperture_end_deg",
                          "> aperture_begin_deg (" + Num(laser.aperture_begin_deg) + ")", Num(laser.aperture_end_deg));
  if (scan.step_end < scan.step_begin)
    throw sim::InputError({}, k + "scan.step_end", ">= step_begin (" + Num(scan.step_begin) + ")", Num(scan.step_end));
  if (triangulation.cone_family) CheckConeFamily(*triangulation.cone_family, scan, k + "triangulation.cone_family");
  // the centres must be inside their ports
  if (!(camera_port.inner_offset_m > 0.0))
    throw sim::InputError({}, k + "camera_port.inner_offset_m", "> 0 (camera centre inside the port)",
                          Num(camera_port.inner_offset_m));
  const Eigen::Vector3d nl = laser_port.normal.normalized();
  const Eigen::Vector3d t_CM = mirror.X_CM.translation_m;
  if (!(nl.dot(t_CM) < laser_port.inner_offset_m))
    throw sim::InputError({}, k + "laser_port.inner_offset_m",
                          "> n·t_CM = " + Num(nl.dot(t_CM)) + " (mirror inside the port)",
                          Num(laser_port.inner_offset_m));
}

FlatPortGeometry MakePortGeometry(const PortConfig& port, const LaserScannerConfig& config) {
  return {.normal = port.normal.normalized(),
          .inner_offset_m = port.inner_offset_m,
          .thickness_m = port.thickness_m,
          .n_inside = config.air_index,
          .n_glass = port.glass_index,
          .n_outside = config.in_air ? config.air_index : config.water_index};
}

LaserScannerOptics BuildOptics(const LaserScannerConfig& config) {
  GalvoMirror mirror;
  mirror.step_rad = config.mirror.step_deg * kDeg;
  mirror.surface_offset_m = config.mirror.surface_offset_m;
  mirror.X_CM = sim::ToIsometry(config.mirror.X_CM.ToPoseVec());
  return {RefractiveCamera(config.camera.ToIntrinsics(), MakePortGeometry(config.camera_port, config)),
          LaserProjector(sim::ToIsometry(config.laser.X_CL.ToPoseVec()), mirror,
                         MakePortGeometry(config.laser_port, config), config.laser.aperture_begin_deg * kDeg,
                         config.laser.aperture_end_deg * kDeg)};
}

}  // namespace seatwin::optics
