#pragma once
/// @file
/// Configuration of the refracting laser-line scanner (Palomer Ch.4 §3.1, Ch.6 §3.1) in the scenario
/// protocol of sim/config.h (`Serialize` + `Validate`), and the builder of its immutable optical model.
///
/// Frames: everything is given in the camera optical frame C (x right, y down, z forward, metres); the
/// scanner's mount on the vehicle is the camera pose, owned by the scenario (`X_BS`).
///
/// Parameter table (defaults: a 1920×1200 camera behind a 10 mm PMMA port; the mirror 0.2 m to the right
/// of the camera; a 55° fan; the laser port tilted 15° towards the camera; sea water):
/// | key | unit | default | meaning |
/// |---|---|---|---|
/// | camera.{width_px,height_px} | px | 1920, 1200 | sensor size |
/// | camera.{fx_px,fy_px,cx_px,cy_px} | px | 1900, 1900, 959.5, 599.5 | pinhole |
/// | camera.{k1,k2,k3,p1,p2} | – | −0.05, 0.02, 0, 1e-4, −1e-4 | Brown–Conrady distortion |
/// | camera_port / laser_port.normal | unit, C | z / (−sin15°, 0, cos15°) | inside → water |
/// | *_port.inner_offset_m | m | 0.01 / −0.0218 | n·p of the inner interface |
/// | *_port.thickness_m | m | 0.01 | glass thickness |
/// | *_port.glass_index | – | 1.49 | PMMA |
/// | air_index, water_index | – | 1.0003, 1.34 | media |
/// | in_air | bool | false | the outside medium is air (calibration in air) |
/// | mirror.step_deg | deg | 0.008 | ρ, galvanometer mechanical step |
/// | mirror.surface_offset_m | m | 0.002 | δ |
/// | mirror.X_CM | pose | (0.2, 0, 0), rpy (38°, 0, 90°) | axis x_M ∥ y_C |
/// | laser.X_CL | pose | (0.25, 0, 0), rpy (180°, 0, 180°) | fans along ±y_C towards the mirror |
/// | laser.aperture_{begin,end}_deg | deg | −27.5, 27.5 | fan [α0, α1] |
/// | laser.rays_per_line | – | 2048 | rays traced per image |
/// | laser.power_w | W | 0.05 | optical power of the fan |
/// | laser.sheet_thickness_m, laser.sheet_divergence_mrad | m, mrad | 0.0005, 1.0 | 1/e² sheet thickness |
/// | scan.step_{begin,end,stride} | steps | −1375, 1375, 1 | mirror steps of one scan |
/// | scan.camera_rate_hz | Hz | 250 | one image per step |
/// | water.attenuation_c_per_m | 1/m | 0.151 | beam attenuation c = a + b (Petzold clear ocean) |
/// | water.backscatter_per_m_sr | 1/(m·sr) | 0.002 | β(π−ψ) for the light curtain |
/// | imaging.* | | | exposure, sensor noise, ADC (see ImagingConfig) |
/// | triangulation.method | – | cone | cone, plane or ray |
/// | triangulation.cone_family | | absent | a fitted cone family (ConeFamilyConfig): the scan's cones from it |

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "optics/laser_projector.h"
#include "optics/refractive_camera.h"
#include "sim/config.h"

namespace seatwin::optics {

/// Pinhole intrinsics and distortion.
struct PinholeConfig {
  int width_px = 1920;
  int height_px = 1200;
  double fx_px = 1900.0, fy_px = 1900.0, cx_px = 959.5, cy_px = 599.5;
  double k1 = -0.05, k2 = 0.02, k3 = 0.0, p1 = 1e-4, p2 = -1e-4;

  template <class A>
  void Serialize(A* a) {
    a->Visit("width_px", &width_px, sim::Range{1, 65536});
    a->Visit("height_px", &height_px, sim::Range{1, 65536});
    a->Visit("fx_px", &fx_px, sim::Range{1e-3, 1e7});
    a->Visit("fy_px", &fy_px, sim::Range{1e-3, 1e7});
    a->Visit("cx_px", &cx_px);
    a->Visit("cy_px", &cy_px);
    a->Visit("k1", &k1);
    a->Visit("k2", &k2);
    a->Visit("k3", &k3);
    a->Visit("p1", &p1);
    a->Visit("p2", &p2);
  }
  PinholeIntrinsics ToIntrinsics() const;
  bool operator==(const PinholeConfig&) const = default;
};

/// A flat viewport (two parallel interfaces).
struct PortConfig {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< in C, inside → water (normalised on build)
  double inner_offset_m = 0.01;                       ///< n·p of the inner interface, in C
  double thickness_m = 0.01;                          ///< > 0
  double glass_index = 1.49;                          ///< > 0

  template <class A>
  void Serialize(A* a) {
    a->Visit("normal", &normal);
    a->Visit("inner_offset_m", &inner_offset_m);
    a->Visit("thickness_m", &thickness_m, sim::Range{1e-6, 1.0});
    a->Visit("glass_index", &glass_index, sim::Range{1.0, 4.0});
  }
  bool operator==(const PortConfig&) const = default;
};

/// Mirror–galvanometer Π.
struct MirrorConfig {
  double step_deg = 0.008;          ///< ρ
  double surface_offset_m = 0.002;  ///< δ
  sim::PoseConfig X_CM{.translation_m = {0.2, 0.0, 0.0}, .rpy_deg = {38.0, 0.0, 90.0}};

  template <class A>
  void Serialize(A* a) {
    a->Visit("step_deg", &step_deg, sim::Range{1e-6, 10.0});
    a->Visit("surface_offset_m", &surface_offset_m, sim::Range{-0.1, 0.1});
    a->Visit("X_CM", &X_CM);
  }
  bool operator==(const MirrorConfig&) const = default;
};

/// The line laser.
struct FanConfig {
  sim::PoseConfig X_CL{.translation_m = {0.25, 0.0, 0.0}, .rpy_deg = {180.0, 0.0, 180.0}};
  double aperture_begin_deg = -27.5;
  double aperture_end_deg = 27.5;
  int rays_per_line = 2048;
  double power_w = 0.05;
  double sheet_thickness_m = 0.0005;
  double sheet_divergence_mrad = 1.0;

  template <class A>
  void Serialize(A* a) {
    a->Visit("X_CL", &X_CL);
    a->Visit("aperture_begin_deg", &aperture_begin_deg, sim::Range{-89.0, 89.0});
    a->Visit("aperture_end_deg", &aperture_end_deg, sim::Range{-89.0, 89.0});
    a->Visit("rays_per_line", &rays_per_line, sim::Range{2, 1 << 20});
    a->Visit("power_w", &power_w, sim::Range{0.0, 100.0});
    a->Visit("sheet_thickness_m", &sheet_thickness_m, sim::Range{1e-6, 0.1});
    a->Visit("sheet_divergence_mrad", &sheet_divergence_mrad, sim::Range{0.0, 100.0});
  }
  bool operator==(const FanConfig&) const = default;
};

/// The mirror steps of one scan and the camera trigger rate (one image per step).
struct ScanConfig {
  int step_begin = -1375;
  int step_end = 1375;  ///< inclusive
  int step_stride = 1;
  double camera_rate_hz = 250.0;

  template <class A>
  void Serialize(A* a) {
    a->Visit("step_begin", &step_begin);
    a->Visit("step_end", &step_end);
    a->Visit("step_stride", &step_stride, sim::Range{1, 1e6});
    a->Visit("camera_rate_hz", &camera_rate_hz, sim::Range{1e-3, 1e5});
  }
  int LineCount() const { return step_end < step_begin ? 0 : (step_end - step_begin) / step_stride + 1; }
  bool operator==(const ScanConfig&) const = default;
};

/// Water optics at the laser wavelength (docs/physics.md §3.1, §3.2).
struct WaterConfig {
  double attenuation_c_per_m = 0.151;   ///< beam attenuation c, both legs (Beer–Lambert)
  double backscatter_per_m_sr = 0.002;  ///< volume scattering β near 180°, light curtain
  int backscatter_samples = 8;          ///< samples per laser ray along its water leg (0 = off)

  template <class A>
  void Serialize(A* a) {
    a->Visit("attenuation_c_per_m", &attenuation_c_per_m, sim::Range{0.0, 100.0});
    a->Visit("backscatter_per_m_sr", &backscatter_per_m_sr, sim::Range{0.0, 100.0});
    a->Visit("backscatter_samples", &backscatter_samples, sim::Range{0, 1024});
  }
  bool operator==(const WaterConfig&) const = default;
};

/// Sensor radiometry and noise (EMVA-1288 style).
struct ImagingConfig {
  double exposure_s = 0.0004;
  double pixel_etendue_m2_sr = 3e-12;  ///< A_pixel·π/(4N²): pixel irradiance per scene radiance × area
  double quantum_efficiency = 0.6;
  double wavelength_nm = 532.0;
  double ambient_e = 30.0;      ///< ambient light, electrons per pixel per exposure
  double optics_blur_px = 0.7;  ///< Gaussian PSF σ added to the stripe width
  int speckle_looks = 8;        ///< speckle as Gamma(M, 1/M) multiplicative noise (0 = off)
  double read_noise_e = 5.0;
  double full_well_e = 20000.0;
  int adc_bits = 12;
  bool noise = true;  ///< false: deterministic, noise-free image (tests)

  template <class A>
  void Serialize(A* a) {
    a->Visit("exposure_s", &exposure_s, sim::Range{1e-9, 10.0});
    a->Visit("pixel_etendue_m2_sr", &pixel_etendue_m2_sr, sim::Range{0.0, 1.0});
    a->Visit("quantum_efficiency", &quantum_efficiency, sim::Range{0.0, 1.0});
    a->Visit("wavelength_nm", &wavelength_nm, sim::Range{200.0, 2000.0});
    a->Visit("ambient_e", &ambient_e, sim::Range{0.0, 1e9});
    a->Visit("optics_blur_px", &optics_blur_px, sim::Range{0.0, 100.0});
    a->Visit("speckle_looks", &speckle_looks, sim::Range{0, 1000});
    a->Visit("read_noise_e", &read_noise_e, sim::Range{0.0, 1e6});
    a->Visit("full_well_e", &full_well_e, sim::Range{1.0, 1e9});
    a->Visit("adc_bits", &adc_bits, sim::Range{1, 24});
    a->Visit("noise", &noise);
  }
  bool operator==(const ImagingConfig&) const = default;
};

/// A fitted cone family (optics/cone_family.h, (F1)) in a scanner description: the cones of every step as
/// Chebyshev series, so a scan's sheets need no per-step fit. Its frame R0 is ConeFamilyFrame(laser_port.normal).
struct ConeFamilyConfig {
  double step_begin = 0.0, step_end = 1.0;  ///< s0 < s1: the steps it was fitted over (no extrapolation)
  int degree = 8;                           ///< D
  double margin_fraction = 0.02;            ///< the β extent's widening per side
  std::vector<double> coefficients;         ///< c_ij row-major, 10 × (D + 1): apex, w, log a, b, β_lo, β_hi

  template <class A>
  void Serialize(A* a) {
    a->Visit("step_begin", &step_begin);
    a->Visit("step_end", &step_end);
    a->Visit("degree", &degree, sim::Range{0, 64});
    a->Visit("margin_fraction", &margin_fraction, sim::Range{0.0, 1.0});
    a->Visit("coefficients", &coefficients);
  }
  bool operator==(const ConeFamilyConfig&) const = default;
};

/// How laser-line pixels become points.
struct TriangulationConfig {
  std::string method = "cone";  ///< cone (closed form), plane, ray (1-D minimisation over α)
  int fit_rays = 35;            ///< rays per step sampled for the cone/plane fit (Ch.6 §4.1.5)
  int fit_points_per_ray = 6;   ///< samples span the working range (the thesis's study: 5 × 0.1 m)
  double fit_first_m = 0.2;     ///< first sample, beyond the outer port interface
  double fit_spacing_m = 0.25;
  std::string detector = "gaussian";     ///< com, gaussian, blais_rioux
  double detection_threshold_dn = 40.0;  ///< minimum peak above background
  /// the cones of a calibrated description (CalibrateScan takes its sheets from it); absent: a fit per step
  std::optional<ConeFamilyConfig> cone_family;

  template <class A>
  void Serialize(A* a) {
    a->Visit("method", &method, sim::OneOf{{"cone", "plane", "ray"}});
    a->Visit("fit_rays", &fit_rays, sim::Range{3, 100000});
    a->Visit("fit_points_per_ray", &fit_points_per_ray, sim::Range{2, 10000});
    a->Visit("fit_first_m", &fit_first_m, sim::Range{0.0, 100.0});
    a->Visit("fit_spacing_m", &fit_spacing_m, sim::Range{1e-6, 100.0});
    a->Visit("detector", &detector, sim::OneOf{{"com", "gaussian", "blais_rioux"}});
    a->Visit("detection_threshold_dn", &detection_threshold_dn, sim::Range{0.0, 1e9});
    a->Visit("cone_family", &cone_family);
  }
  bool operator==(const TriangulationConfig&) const = default;
};

/// The whole scanner.
struct LaserScannerConfig {
  PinholeConfig camera;
  PortConfig camera_port;
  PortConfig laser_port{.normal = {-0.25881904510252074, 0.0, 0.96592582628906831},
                        .inner_offset_m = -0.0217638090205041,
                        .thickness_m = 0.01,
                        .glass_index = 1.49};
  double air_index = 1.0003;
  double water_index = 1.34;
  bool in_air = false;
  MirrorConfig mirror;
  FanConfig laser;
  ScanConfig scan;
  WaterConfig water;
  ImagingConfig imaging;
  TriangulationConfig triangulation;

  template <class A>
  void Serialize(A* a) {
    a->Visit("camera", &camera);
    a->Visit("camera_port", &camera_port);
    a->Visit("laser_port", &laser_port);
    a->Visit("air_index", &air_index, sim::Range{1.0, 4.0});
    a->Visit("water_index", &water_index, sim::Range{1.0, 4.0});
    a->Visit("in_air", &in_air);
    a->Visit("mirror", &mirror);
    a->Visit("laser", &laser);
    a->Visit("scan", &scan);
    a->Visit("water", &water);
    a->Visit("imaging", &imaging);
    a->Visit("triangulation", &triangulation);
  }

  /// Cross-field checks the per-field ranges cannot express.
  /// @throws sim::InputError with the key path below `key_prefix` (e.g. "sensors.laser").
  void Validate(const std::string& key_prefix = "laser") const;

  bool operator==(const LaserScannerConfig&) const = default;
};

/// The immutable optical model built from a config: camera behind Ω_C and projector behind Ω_L.
struct LaserScannerOptics {
  RefractiveCamera camera;
  LaserProjector projector;
};

/// The port geometry with this config's media (water, or air in the in-air mode).
FlatPortGeometry MakePortGeometry(const PortConfig& port, const LaserScannerConfig& config);

/// Builds the optical model. @pre config.Validate() passed.
LaserScannerOptics BuildOptics(const LaserScannerConfig& config);

}  // namespace seatwin::optics
