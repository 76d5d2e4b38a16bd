#include "sensors/mbes/mbes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include "sensors/mbes/echo_detection.h"
#include "sim/assert.h"
#include "sim/parallel_for.h"
#include "sim/rng.h"

namespace seatwin::sensors::mbes {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
// beams traced per IntersectBatch call: 16 beams × 35 sub-rays (the default grid) and their 16 axes fill
// whole 16-ray packets (8 left half-empty packets: 5 % more packets per ping)
constexpr std::size_t kBeamsPerBlock = 16;
Eigen::Vector3d BeamDirection(double beta, double v) {
  return Eigen::Vector3d(std::sin(v), std::cos(v) * std::sin(beta), std::cos(v) * std::cos(beta));
}

// the sub-rays of one beam that hit inside the range gate (structure of arrays, capacity K)
struct SubrayHits {
  std::vector<std::size_t> j;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ab;  // (across, along) cell of sub-ray j
  std::vector<double> r, L, cos_inc, mu, att;
  std::vector<Eigen::Vector3d> n;
  void Resize(std::size_t k) {
    if (j.size() == k) return;
    for (auto* v : {&r, &L, &cos_inc, &mu, &att}) v->resize(k);
    j.resize(k);
    ab.resize(k);
    n.resize(k);
  }
};

}  // namespace

// per-ping values shared by all blocks
struct MbesModel::PingContext {
  Eigen::Isometry3d X_WS;             // true sensor pose
  Eigen::Isometry3d X_WS_processing;  // what processing believes (true vehicle, nominal mount, encoders)
  double absorption_np_per_m;         // α·ln10/10 (1/m): two-way intensity loss e^{−2·this·L}
  std::span<const double> mu_lin;     // 10^(μ/10) per material id
  std::uint64_t seed, ping_index;
  DetectionParams detection;
};

// per-worker buffers, reused across blocks
struct MbesModel::Scratch {
  std::vector<render::Ray> rays, seg_rays, axis;
  std::vector<render::Hit> hits, axis_hits;
  std::vector<render::Hit> final_hits;         // the hit ending each path
  std::vector<double> path_length, path_time;  // layered water only (else from the hit)
  std::vector<int> active, layer;
  std::vector<Eigen::Vector3d> pos, dir;
  std::vector<double> remaining;
  std::vector<Scatterer> scatterers;
  SubrayHits sub;
  Envelope envelope;
  DetectionScratch detection;
  std::size_t rays_traced = 0;
  std::size_t outliers = 0;
};

// the end of one acoustic path: its hit, length, one-way time and final direction
struct MbesModel::PathEnd {
  bool valid;
  double length_m, time_s;
  const Eigen::Vector3d* dir_W;
  const render::Hit* hit;
};

// one beam's report before the processing geometry
struct MbesModel::BeamReport {
  bool valid = false;
  double range_m = 0.0, sigma_range_m = 0.0, sigma_angle_rad = 0.0, level_db = 0.0;
};

MbesModel::MbesModel(const MbesConfig& config, const MbesMount& mount, std::string name, const std::string& key_prefix)
    : config_(config),
      mount_(mount),
      name_(std::move(name)),
      profile_((config.Validate(key_prefix), config.sound_speed_profile)),
      pattern_(BeamPatternFromName(config.beam_pattern)) {
  beam_stream_ = sim::StreamId(name_ + ".beam");
  sl_lin_ = std::pow(10.0, config_.source_level_db / 10.0);
  const bool level0 = config_.mode == "level0";
  const int na = level0 ? 1 : config_.subrays_across, nb = level0 ? 1 : config_.subrays_along;
  subrays_ = na * nb;
  // beam angles: equal steps in β or in tan β
  const int n = config_.beam_count;
  const double half = 0.5 * config_.swath_deg * kDegToRad;
  for (int i = 0; i < n; ++i) {
    const double f = n == 1 ? 0.0 : -1.0 + 2.0 * i / (n - 1);
    beam_angle_.push_back(config_.beam_spacing == "equiangular" ? f * half : std::atan(f * std::tan(half)));
  }
  // the path-length limit: max range at the fastest layer speed
  double c_max = 0.0;
  for (int i = 0; i < profile_.layer_count(); ++i) c_max = std::max(c_max, profile_.LayerSpeed(i));
  max_path_m_ = config_.max_range_m * c_max / config_.assumed_sound_speed_mps * 1.001;
  // pattern integrals scale with the width: ∫P(θ; w) over ±s·w = w·∫P(x; 1) over ±s
  const double s = config_.subray_span_beamwidths;
  const double psi_unit = IntegratedBeamPattern(pattern_, 1.0, s);
  const double bw_tx = config_.beamwidth_along_deg * kDegToRad;
  na_ = na;
  nb_ = nb;
  for (int a = 0; a < na; ++a)
    for (int b = 0; b < nb; ++b) subray_ab_.emplace_back(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b));
  dv_ = 2.0 * s * bw_tx / nb;
  // along-track cells, shared by all beams
  for (int b = 0; b < nb; ++b) {
    const double v = level0 ? 0.0 : (b + 0.5) * dv_ - s * bw_tx;
    along_.push_back({std::sin(v), std::cos(v), level0 ? 1.0 : BeamPowerPattern(pattern_, v, bw_tx) * dv_});
  }
  // across-track cells per beam, cell-centred over ±s beamwidths
  for (int i = 0; i < n; ++i) {
    const double beta = beam_angle_[static_cast<std::size_t>(i)];
    const double bw_rx = beamwidth_across_rad(i);
    axis_S_.push_back(BeamDirection(beta, 0.0));
    phase_window_rad_.push_back(config_.phase_window_beamwidths * bw_rx);
    // split-aperture halves of an array whose −3 dB width is bw_rx = 0.886 λ/L: baseline a = L/2, κ = 2πa/λ
    phase_per_angle_.push_back(std::numbers::pi * 0.886 / bw_rx);
    const double du = 2.0 * s * bw_rx / na;
    beam_du_.push_back(du);
    psi_sr_.push_back(psi_unit * bw_rx * psi_unit * bw_tx);
    for (int a = 0; a < na; ++a) {
      const double u = level0 ? 0.0 : (a + 0.5) * du - s * bw_rx;
      across_.push_back({u, std::sin(beta + u), std::cos(beta + u),
                         level0 ? psi_sr_.back() : BeamPowerPattern(pattern_, u, bw_rx) * du});
    }
  }
}

double MbesModel::beamwidth_across_rad(int beam) const {
  const double w = config_.beamwidth_across_deg * kDegToRad;
  if (!config_.steering_widening) return w;
  return w / std::max(0.05, std::cos(beam_angle_[static_cast<std::size_t>(beam)]));
}

std::size_t MbesModel::beams_per_block() { return kBeamsPerBlock; }

double MbesModel::equivalent_solid_angle_sr(int beam) const { return psi_sr_[static_cast<std::size_t>(beam)]; }

Eigen::Isometry3d MbesModel::TrueSensorPose(const sim::PoseVec& X_WB, double pan_rad, double tilt_rad) const {
  Eigen::Isometry3d X_MS = Eigen::Isometry3d::Identity();
  X_MS.linear() = PanTiltRotation(pan_rad, tilt_rad);
  return sim::ToIsometry(X_WB) * sim::ToIsometry(mount_.X_BS_true) * X_MS;
}

void MbesModel::LaunchRays(const Eigen::Isometry3d& X_WS, std::vector<render::Ray>* rays) const {
  rays->resize(beam_angle_.size() * static_cast<std::size_t>(subrays_));
  std::size_t j = 0;
  for (std::size_t beam = 0; beam < beam_angle_.size(); ++beam)
    for (int a = 0; a < na_; ++a)
      for (const Along& v : along_) {
        const Across& u = across_[beam * static_cast<std::size_t>(na_) + static_cast<std::size_t>(a)];
        const Eigen::Vector3d d_S(v.sin_v, v.cos_v * u.sin_bu, v.cos_v * u.cos_bu);
        (*rays)[j++] = render::Ray{X_WS.translation(), X_WS.linear() * d_S, 0.0, max_path_m_};
      }
}

void MbesModel::TracePaths(const render::RayScene& scene, Scratch* sc) const {
  const std::size_t n = sc->rays.size();
  sc->final_hits.resize(n);
  // homogeneous water: one straight query per ray, the hits are the path ends
  if (profile_.homogeneous()) {
    scene.IntersectBatch(sc->rays, sc->final_hits);
    sc->rays_traced += n;
    return;
  }
  for (render::Hit& h : sc->final_hits) h.valid = false;
  sc->path_length.assign(n, 0.0);
  sc->path_time.assign(n, 0.0);
  // layered water: one query per layer segment for the rays still travelling
  sc->active.resize(n);
  sc->layer.resize(n);
  sc->pos.resize(n);
  sc->dir.resize(n);
  sc->remaining.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    sc->active[j] = static_cast<int>(j);
    sc->pos[j] = sc->rays[j].origin_W;
    sc->dir[j] = sc->rays[j].dir_W;
    sc->layer[j] = profile_.LayerOf(sc->pos[j].z());
    sc->remaining[j] = sc->rays[j].t_max_m;
  }
  const int max_rounds = 4 * profile_.layer_count() + 16;
  for (int round = 0; round < max_rounds && !sc->active.empty(); ++round) {
    const std::size_t m = sc->active.size();
    sc->seg_rays.resize(m);
    sc->hits.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
      const int j = sc->active[k];
      render::Ray& r = sc->seg_rays[k];
      r.origin_W = sc->pos[j];
      r.dir_W = sc->dir[j];
      r.t_min_m = 0.0;
      r.t_max_m = std::min(std::max(0.0, profile_.DistanceToBoundary(sc->layer[j], sc->pos[j].z(), sc->dir[j])),
                           sc->remaining[j]);
    }
    scene.IntersectBatch(std::span<const render::Ray>(sc->seg_rays.data(), m),
                         std::span<render::Hit>(sc->hits.data(), m));
    sc->rays_traced += m;
    std::size_t kept = 0;
    for (std::size_t k = 0; k < m; ++k) {
      const int j = sc->active[k];
      const double c = profile_.LayerSpeed(sc->layer[j]);
      const render::Hit& h = sc->hits[k];
      if (h.valid) {
        // the segment ends on the scene
        sc->final_hits[j] = h;
        sc->path_length[j] += h.distance_m;
        sc->path_time[j] += h.distance_m / c;
        continue;
      }
      // no hit: advance to the boundary and refract, unless the path budget is spent
      const double s = sc->seg_rays[k].t_max_m;
      if (!std::isfinite(s) || s >= sc->remaining[j]) continue;
      sc->pos[j] += sc->dir[j] * s;
      sc->path_length[j] += s;
      sc->path_time[j] += s / c;
      sc->remaining[j] -= s;
      const int next = sc->dir[j].z() > 0.0 ? sc->layer[j] + 1 : sc->layer[j] - 1;
      const Eigen::Vector3d d = SoundSpeedProfile::Refract(sc->dir[j], c, profile_.LayerSpeed(next));
      if (d.z() * sc->dir[j].z() > 0.0) sc->layer[j] = next;
      sc->dir[j] = d;
      sc->active[kept++] = j;
    }
    sc->active.resize(kept);
  }
}

MbesModel::PathEnd MbesModel::PathOf(const Scratch& sc, std::size_t j) const {
  const render::Hit& h = sc.final_hits[j];
  if (!profile_.homogeneous()) return PathEnd{h.valid, sc.path_length[j], sc.path_time[j], &sc.dir[j], &h};
  return PathEnd{h.valid, h.distance_m, h.distance_m * (1.0 / profile_.LayerSpeed(0)), &sc.rays[j].dir_W, &h};
}

void MbesModel::LaunchBlock(const PingContext& ping, std::size_t beam_begin, std::size_t beams, Scratch* sc) const {
  const Eigen::Matrix3d R_WS = ping.X_WS.linear();
  const Eigen::Vector3d p_WS = ping.X_WS.translation();
  const std::size_t K = static_cast<std::size_t>(subrays_);
  sc->rays.resize(beams * (K + 1));
  for (std::size_t b = 0, k = 0; b < beams; ++b)
    for (int a = 0; a < na_; ++a)
      for (const Along& v : along_) {
        const Across& u = across_[(beam_begin + b) * static_cast<std::size_t>(na_) + static_cast<std::size_t>(a)];
        sc->rays[k++] = render::Ray{p_WS, R_WS * Eigen::Vector3d(v.sin_v, v.cos_v * u.sin_bu, v.cos_v * u.cos_bu), 0.0,
                                    max_path_m_};
      }
  // then the beam axes, unlimited, for truth (bent like the sub-rays in layered water)
  for (std::size_t b = 0; b < beams; ++b)
    sc->rays[beams * K + b] = render::Ray{p_WS, R_WS * axis_S_[beam_begin + b], 0.0, kInf};
}

void MbesModel::WriteAxisTruth(const PingContext& ping, std::size_t beam_begin, std::size_t beams, const Scratch& sc,
                               MbesOutput* out) const {
  // the axis paths follow the sub-rays in the block's rays; the range is the chord to the (bent) hit
  const std::size_t first = beams * static_cast<std::size_t>(subrays_);
  const Eigen::Vector3d p_WS = ping.X_WS.translation();
  for (std::size_t b = 0; b < beams; ++b) {
    const std::size_t beam = beam_begin + b;
    const render::Hit& ah = sc.final_hits[first + b];
    const double range = profile_.homogeneous() ? ah.distance_m : (ah.point_W - p_WS).norm();
    out->truth.true_range_m[beam] = ah.valid ? static_cast<float>(range) : 0.0f;
    out->truth.hit_W[beam] = ah.valid ? Eigen::Vector3f(ah.point_W.cast<float>()) : Eigen::Vector3f::Zero();
    out->truth.object_id[beam] = ah.valid ? ah.object_id : -1;
  }
}

MbesModel::BeamReport MbesModel::Level0Beam(const PingContext& ping, const Scratch& sc, std::size_t b, std::size_t beam,
                                            sim::Rng* rng) const {
  const MbesConfig& c = config_;
  BeamReport rep;
  const PathEnd p = PathOf(sc, b);
  const double n0 = rng->Normal();
  const double r = c.assumed_sound_speed_mps * p.time_s;
  if (!p.valid || r < c.min_range_m || r > c.max_range_m) return rep;
  rep.valid = true;
  rep.sigma_range_m = std::hypot(c.level0_sigma_range_m, c.level0_sigma_range_fraction * r);
  rep.range_m = r + rep.sigma_range_m * n0;
  const double cos_inc = std::max(1e-6, std::abs(p.hit->normal_W.dot(*p.dir_W)));
  const int mat = p.hit->material_id;
  const double mu_lin = mat >= 0 && static_cast<std::size_t>(mat) < ping.mu_lin.size() ? ping.mu_lin[mat] : 2e-3;
  const double L = p.length_m;
  const double e = sl_lin_ * mu_lin * psi_sr_[beam] * cos_inc * std::exp(-2.0 * ping.absorption_np_per_m * L) / (L * L);
  rep.level_db = 10.0 * std::log10(e);
  return rep;
}

std::size_t MbesModel::GatherSubrayHits(const PingContext& ping, std::size_t b, Scratch* sc) const {
  const MbesConfig& c = config_;
  const std::size_t K = static_cast<std::size_t>(subrays_);
  SubrayHits& sub = sc->sub;
  std::size_t m = 0;
  for (std::size_t j = 0; j < K; ++j) {
    const PathEnd p = PathOf(*sc, b * K + j);
    if (!p.valid || p.length_m <= 0.0) continue;
    const double r = c.assumed_sound_speed_mps * p.time_s;
    if (r < c.min_range_m || r > c.max_range_m) continue;
    const Eigen::Vector3d& n = p.hit->normal_W;
    const double cos_inc = std::abs(n.dot(*p.dir_W));
    if (cos_inc < 1e-6) continue;  // grazing
    const int mat = p.hit->material_id;
    sub.j[m] = j;
    sub.ab[m] = subray_ab_[j];
    sub.r[m] = r;
    sub.L[m] = p.length_m;
    sub.cos_inc[m] = cos_inc;
    sub.n[m] = n;
    sub.mu[m] = mat >= 0 && static_cast<std::size_t>(mat) < ping.mu_lin.size() ? ping.mu_lin[mat] : 2e-3;
    ++m;
  }
  return m;
}

void MbesModel::SonarEquationScatterers(const PingContext& ping, std::size_t beam, std::size_t m, Scratch* sc) const {
  SubrayHits& sub = sc->sub;
  const Eigen::Matrix3d R_WS = ping.X_WS.linear();
  const double du = beam_du_[beam];
  // two-way absorption e^{−2αL}, in a pass of its own so the libm calls of different sub-rays overlap
  const double minus_two_alpha = -2.0 * ping.absorption_np_per_m;
  for (std::size_t i = 0; i < m; ++i) sub.att[i] = std::exp(minus_two_alpha * sub.L[i]);
  sc->scatterers.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    const Across& ua = across_[beam * static_cast<std::size_t>(na_) + sub.ab[i].first];
    const Along& va = along_[sub.ab[i].second];
    const double r = sub.r[i], cos_inc = sub.cos_inc[i];
    const double inv_L = 1.0 / sub.L[i];
    // EL = SL − 2TL + BS + 10 log A, in linear form: SL·μ·w·cos θ·e^{−2αL}/L²
    const double intensity = sl_lin_ * sub.mu[i] * ua.weight * va.weight * cos_inc * sub.att[i] * inv_L * inv_L;
    // the patch's range extent from the range gradient across the sub-ray cell (in acoustic range)
    const Eigen::Vector3d n_S = R_WS.transpose() * sub.n[i];
    const double gu = std::abs(va.cos_v * (n_S.y() * ua.cos_bu - n_S.z() * ua.sin_bu)) * du;
    const double gv = std::abs(n_S.x() * va.cos_v - va.sin_v * (n_S.y() * ua.sin_bu + n_S.z() * ua.cos_bu)) * dv_;
    const double hw = std::min(0.5 * (gu + gv) / cos_inc, 0.25) * r;
    // inside the cell u and r are linked: E[u − u_j | r] = (r − r_j)·a Var u / (a² Var u + b² Var v), with
    // a = ∂r/∂u and b = ∂r/∂v (the range gradient's components), Var u = du²/12, Var v = dv²/12
    const double nd = n_S.y() * va.cos_v * ua.sin_bu + n_S.z() * va.cos_v * ua.cos_bu + n_S.x() * va.sin_v;
    const double dr_du = -r * va.cos_v * (n_S.y() * ua.cos_bu - n_S.z() * ua.sin_bu) / nd;
    const double dr_dv = -r * (n_S.x() * va.cos_v - va.sin_v * (n_S.y() * ua.sin_bu + n_S.z() * ua.cos_bu)) / nd;
    const double den = dr_du * dr_du * du * du + dr_dv * dr_dv * dv_ * dv_;
    sc->scatterers[i] = Scatterer{r, hw, ua.u_rad, intensity, den > 0.0 ? dr_du * du * du / den : 0.0};
  }
}

void MbesModel::BeamEnvelope(const PingContext& ping, std::size_t b, std::size_t beam, sim::Rng* rng,
                             Scratch* sc) const {
  sc->sub.Resize(static_cast<std::size_t>(subrays_));
  const std::size_t m = GatherSubrayHits(ping, b, sc);
  SonarEquationScatterers(ping, beam, m, sc);
  const DetectionParams dp = BeamDetection(ping, beam);
  MeanEnvelope(sc->scatterers, dp, &sc->envelope);
  ReceiveEnvelope(dp, rng, &sc->envelope, &sc->detection);
}

DetectionParams MbesModel::BeamDetection(const PingContext& ping, std::size_t beam) const {
  DetectionParams dp = ping.detection;
  dp.phase_window_rad = phase_window_rad_[beam];
  dp.phase_per_angle = phase_per_angle_[beam];
  return dp;
}

MbesModel::BeamReport MbesModel::PhysicalBeam(const PingContext& ping, std::size_t b, std::size_t beam, sim::Rng* rng,
                                              Scratch* sc) const {
  BeamEnvelope(ping, b, beam, rng, sc);
  const Detection det = DetectBottom(sc->envelope, BeamDetection(ping, beam), &sc->detection);
  BeamReport rep;
  if (!det.valid) return rep;
  // §6: quantisation on top of the detection's own σ
  const double delta = config_.range_resolution_m();
  rep.valid = true;
  rep.range_m = det.range_m;
  double var = det.sigma_range_m * det.sigma_range_m;
  if (config_.range_quantisation) {
    rep.range_m = std::round(rep.range_m / delta) * delta;
    var += delta * delta / 12.0;
  }
  rep.sigma_range_m = std::sqrt(var);
  rep.sigma_angle_rad = det.sigma_angle_rad;
  rep.level_db = 10.0 * std::log10(det.echo_energy);
  return rep;
}

void MbesModel::ApplyFaults(sim::Rng* rng, BeamReport* rep, Scratch* sc) const {
  const MbesConfig& c = config_;
  const double u_drop = rng->Uniform(), u_out = rng->Uniform(), u_out_range = rng->Uniform();
  if (rep->valid && u_drop < c.dropout_probability) rep->valid = false;
  if (rep->valid && u_out < c.outlier_probability) {
    rep->range_m = c.min_range_m + u_out_range * (c.max_range_m - c.min_range_m);
    ++sc->outliers;
  }
  if (rep->valid && (rep->range_m < c.min_range_m || rep->range_m > c.max_range_m)) rep->valid = false;
}

void MbesModel::WriteBeam(const PingContext& ping, std::size_t beam, const BeamReport& rep, MbesOutput* out) const {
  // processing: straight beam at the assumed speed, or the true profile re-traced
  double beta_report = beam_angle_[beam], range_report = rep.range_m;
  if (rep.valid && config_.processing_profile == "true_profile") {
    const Eigen::Vector3d d_W = ping.X_WS_processing.linear() * axis_S_[beam];
    const Eigen::Vector3d p_W = profile_.PointAfterTime(ping.X_WS_processing.translation(), d_W,
                                                        rep.range_m / config_.assumed_sound_speed_mps);
    const Eigen::Vector3d p_S = ping.X_WS_processing.inverse() * p_W;
    beta_report = std::atan2(p_S.y(), p_S.z());
    range_report = std::hypot(p_S.y(), p_S.z());
  }
  const bool v = rep.valid;
  out->ping.beam_angle_rad[beam] = static_cast<float>(beta_report);
  out->ping.valid[beam] = v ? 1 : 0;
  out->ping.range_m[beam] = v ? static_cast<float>(range_report) : 0.0f;
  out->ping.intensity_db[beam] = v ? static_cast<float>(rep.level_db) : 0.0f;
  out->ping.sigma_range_m[beam] = v ? static_cast<float>(rep.sigma_range_m) : 0.0f;
  out->ping.sigma_angle_rad[beam] = v ? static_cast<float>(rep.sigma_angle_rad) : 0.0f;
}

void MbesModel::ProcessBlock(const render::RayScene& scene, const PingContext& ping, std::size_t beam_begin,
                             std::size_t beam_end, Scratch* sc, MbesOutput* out) const {
  const std::size_t beams = beam_end - beam_begin;
  LaunchBlock(ping, beam_begin, beams, sc);
  TracePaths(scene, sc);
  WriteAxisTruth(ping, beam_begin, beams, *sc, out);
  const bool level0 = config_.mode == "level0";
  for (std::size_t b = 0; b < beams; ++b) {
    const std::size_t beam = beam_begin + b;
    sim::Rng rng(ping.seed, beam_stream_, (ping.ping_index << 16) + beam);
    BeamReport rep = level0 ? Level0Beam(ping, *sc, b, beam, &rng) : PhysicalBeam(ping, b, beam, &rng, sc);
    ApplyFaults(&rng, &rep, sc);
    WriteBeam(ping, beam, rep, out);
  }
}

MbesPingRequest MbesModel::BeginPing(const sim::TrajectorySample& truth, MbesState* state, std::uint64_t seed,
                                     std::uint64_t ping_index) const {
  SEATWIN_DEMAND(state != nullptr);
  // pan-and-tilt: true angles and encoder readings at this ping
  sim::Rng ping_rng(seed, sim::StreamId(name_), ping_index);
  AdvancePanTilt(config_.pan_tilt, truth.t_ns, ping_rng, &state->pan_tilt);
  ++state->pings;
  return MbesPingRequest{truth, state->pan_tilt, seed, ping_index};
}

void MbesModel::PreparePing(const render::RayScene& scene, const MbesPingRequest& request, std::vector<double>* mu_lin,
                            PingContext* ping_out, MbesOutput* out_ptr) const {
  const sim::TrajectorySample& truth = request.truth;
  const PanTiltState& ptu = request.pan_tilt;
  PingContext& ping = *ping_out;
  MbesOutput& out = *out_ptr;
  // true and believed sensor poses
  Eigen::Isometry3d X_MS_true = Eigen::Isometry3d::Identity(), X_MS_read = Eigen::Isometry3d::Identity();
  X_MS_true.linear() = PanTiltRotation(ptu.pan_rad, ptu.tilt_rad);
  X_MS_read.linear() = PanTiltRotation(ptu.measured_pan_rad, ptu.measured_tilt_rad);
  const Eigen::Isometry3d X_BS_true = sim::ToIsometry(mount_.X_BS_true) * X_MS_true;
  const Eigen::Isometry3d X_BS_read = sim::ToIsometry(mount_.X_BS_nominal) * X_MS_read;
  const Eigen::Isometry3d X_WB = sim::ToIsometry(truth.X_WB);
  ping.X_WS = X_WB * X_BS_true;
  ping.X_WS_processing = X_WB * X_BS_read;
  // absorption at the sensor's depth, backscatter per material
  const double z = ping.X_WS.translation().z();
  const double alpha_db = AinslieMcColmAbsorptionDbPerM(config_.frequency_hz, profile_.TemperatureAt(z),
                                                        profile_.SalinityAt(z), std::max(0.0, z), config_.ph);
  ping.absorption_np_per_m = alpha_db * std::log(10.0) / 10.0;  // intensity: 10^(−2αL/10) = e^{−2·this·L}
  mu_lin->clear();
  for (const scenes::Material& m : scene.scene().materials)
    mu_lin->push_back(std::pow(10.0, m.backscatter_mu_db / 10.0));
  ping.mu_lin = *mu_lin;
  ping.seed = request.seed;
  ping.ping_index = request.ping_index;
  ping.detection.bin_m = config_.range_resolution_m();
  ping.detection.noise_power = std::pow(10.0, config_.noise_level_db / 10.0);
  ping.detection.threshold_power = ping.detection.noise_power * std::pow(10.0, config_.detection_threshold_db / 10.0);
  ping.detection.kind = config_.detection == "amplitude" ? DetectionKind::kAmplitude
                        : config_.detection == "phase"   ? DetectionKind::kPhase
                                                         : DetectionKind::kBlend;
  ping.detection.max_bins = config_.max_envelope_bins;
  ping.detection.speckle = config_.speckle;
  // output records
  const std::size_t n = beam_angle_.size();
  out.ping.t_ns = truth.t_ns + sim::SecondsToNs(config_.latency_s);
  out.ping.ping_index = request.ping_index;
  out.ping.sweep_index = ptu.sweep_index;
  out.ping.p_BS_B = X_BS_read.translation();
  out.ping.q_BS = Eigen::Quaterniond(X_BS_read.linear()).normalized();
  if (out.ping.q_BS.w() < 0.0) out.ping.q_BS.coeffs() *= -1.0;
  out.ping.beam_angle_rad.assign(n, 0.0f);
  out.ping.range_m.assign(n, 0.0f);
  out.ping.valid.assign(n, 0);
  out.ping.intensity_db.assign(n, 0.0f);
  out.ping.sigma_range_m.assign(n, 0.0f);
  out.ping.sigma_angle_rad.assign(n, 0.0f);
  out.truth.t_ns = truth.t_ns;
  out.truth.ping_index = request.ping_index;
  out.truth.X_WB = truth.X_WB;
  out.truth.p_BS_B = X_BS_true.translation();
  out.truth.q_BS = Eigen::Quaterniond(X_BS_true.linear()).normalized();
  if (out.truth.q_BS.w() < 0.0) out.truth.q_BS.coeffs() *= -1.0;
  out.truth.true_range_m.assign(n, 0.0f);
  out.truth.hit_W.assign(n, Eigen::Vector3f::Zero());
  out.truth.object_id.assign(n, -1);
}

MbesOutput MbesModel::Sample(const render::RayScene& scene, const sim::TrajectorySample& truth, MbesState* state,
                             std::uint64_t seed, std::uint64_t ping_index, sim::WorkerPool& pool,
                             MbesPingStats* stats) const {
  SEATWIN_DEMAND(state != nullptr);
  return TracePing(scene, BeginPing(truth, state, seed, ping_index), pool, stats);
}

MbesOutput MbesModel::Sample(const render::RayScene& scene, const sim::TrajectorySample& truth, MbesState* state,
                             std::uint64_t seed, std::uint64_t ping_index, int threads, MbesPingStats* stats) const {
  SEATWIN_DEMAND(state != nullptr && threads >= 1);
  const MbesPingRequest request = BeginPing(truth, state, seed, ping_index);
  if (threads == 1) {
    Workspace workspace;
    return TracePing(scene, request, &workspace, stats);
  }
  sim::WorkerPool pool(threads);
  return TracePing(scene, request, pool, stats);
}

MbesOutput MbesModel::TracePing(const render::RayScene& scene, const MbesPingRequest& request, sim::WorkerPool& pool,
                                MbesPingStats* stats) const {
  // per-thread scratch owned by this call
  std::vector<Scratch> scratch(static_cast<std::size_t>(pool.threads()));
  std::vector<double> mu_lin;
  PingContext ping;
  MbesOutput out;
  PreparePing(scene, request, &mu_lin, &ping, &out);
  // beams in blocks over the threads
  pool.Run(beam_angle_.size(), kBeamsPerBlock, [&](int worker, std::size_t begin, std::size_t end) {
    ProcessBlock(scene, ping, begin, end, &scratch[static_cast<std::size_t>(worker)], &out);
  });
  if (stats != nullptr) {
    *stats = {};
    for (const Scratch& s : scratch) {
      stats->rays_traced += s.rays_traced;
      stats->outliers += s.outliers;
    }
    for (std::uint8_t v : out.ping.valid) stats->valid_beams += v;
  }
  return out;
}

Envelope MbesModel::ReceivedEnvelope(const render::RayScene& scene, const MbesPingRequest& request, int beam) const {
  SEATWIN_DEMAND(config_.mode != "level0" && beam >= 0 && static_cast<std::size_t>(beam) < beam_angle_.size());
  const std::size_t i = static_cast<std::size_t>(beam);
  Scratch sc;
  std::vector<double> mu_lin;
  PingContext ping;
  MbesOutput out;
  PreparePing(scene, request, &mu_lin, &ping, &out);
  LaunchBlock(ping, i, 1, &sc);
  TracePaths(scene, &sc);
  sim::Rng rng(ping.seed, beam_stream_, (ping.ping_index << 16) + i);
  BeamEnvelope(ping, 0, i, &rng, &sc);
  return sc.envelope;
}

MbesModel::Workspace::Workspace() : scratch_(std::make_unique<Scratch>()) {}
MbesModel::Workspace::~Workspace() = default;
MbesModel::Workspace::Workspace(Workspace&&) noexcept = default;
MbesModel::Workspace& MbesModel::Workspace::operator=(Workspace&&) noexcept = default;

MbesOutput MbesModel::TracePing(const render::RayScene& scene, const MbesPingRequest& request, Workspace* workspace,
                                MbesPingStats* stats) const {
  SEATWIN_DEMAND(workspace != nullptr && workspace->scratch_ != nullptr);
  PingContext ping;
  MbesOutput out;
  PreparePing(scene, request, &workspace->mu_lin_, &ping, &out);
  // the same blocks as the pooled overload, in order on this thread
  const std::size_t n = beam_angle_.size();
  Scratch& sc = *workspace->scratch_;
  sc.rays_traced = sc.outliers = 0;
  for (std::size_t begin = 0; begin < n; begin += kBeamsPerBlock)
    ProcessBlock(scene, ping, begin, std::min(n, begin + kBeamsPerBlock), &sc, &out);
  if (stats != nullptr) {
    *stats = {};
    stats->rays_traced = sc.rays_traced;
    stats->outliers = sc.outliers;
    for (std::uint8_t v : out.ping.valid) stats->valid_beams += v;
  }
  return out;
}

}  // namespace seatwin::sensors::mbes
