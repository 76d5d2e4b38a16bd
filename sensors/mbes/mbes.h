#pragma once
/// @file
/// The multibeam echosounder model: beams of sub-rays traced through the layered water column against a
/// `render::RayScene`, the sonar equation per sub-ray, echo-envelope bottom detection and its noise, on an
/// optional pan-and-tilt unit (docs/physics.md §4; thesis Ch.2 §2).
///
/// Frames (sim/records.h): S is the sensor frame (x forward, y starboard, z down along nadir); beam i
/// points along d_S(β_i) = [0, sin β_i, cos β_i]. The true sensor pose is X_WS = X_WB ⊕ X_BM ⊕ R_MS(pan,
/// tilt) with X_BM the true mount; the record's mount pose is the nominal mount ∘ R_MS(measured encoders),
/// as translation + quaternion (valid at 90° tilt). Sub-ray (a, b) of beam i leaves along
/// d_S = [sin v_b, cos v_b sin(β_i + u_a), cos v_b cos(β_i + u_a)] with u across and v along track.
///
/// Measurement equation (physical mode), per sub-ray j hitting the scene after path length L_j and one-way
/// time τ_j (Snell-bent path): the sonar equation EL_j = SL − 2(20 log L_j + α L_j) + BS_j + 10 log A_j,
/// BS_j = μ + 10 log cos²θ_inc (Lambert), A_j = L_j² ΔΩ_j P_tx(v) P_rx(u) / cos θ_inc (the pattern-weighted
/// beam-limited patch), α from Ainslie–McColm at the sensor's depth; acoustic range r_j = c_a·τ_j with c_a
/// the assumed speed. The sub-rays discretise the footprint into a mean envelope; the received envelope has
/// speckle per resolution cell (one complex Gaussian per (beam, range sample)) and receiver noise of
/// `noise_level_db` (dB re 1 µPa²) per sample, and detection on it (echo_detection.h) gives the beam's range
/// r̂ and its predicted σ; the report is ρ = q(r̂) with q the c_a/(2B) grid; the polar point is
/// g(β, ρ) = ρ [0, sin β, cos β] (Ch.2 Eq (15)) and P_δ = diag(σ_ρ², σ_β²) (Ch.2 Eq (16)) with
/// σ_ρ² = σ²_detection + δ²/12. Level 0: one ray along the axis, ρ = c_a·τ + N(0, σ₀² + (f·ρ)²). Processing
/// with `true_profile` re-traces the launch direction (vehicle attitude, nominal mount) through the true profile
/// for τ and reports that point's polar coordinates in S instead (its small out-of-plane x component, when
/// S's y–z plane is not vertical, is dropped). Truth: the beam axis traced like the sub-rays (bent in layered
/// water); `true_range_m` is the chord from the sensor to its hit `hit_W`.
///
/// Randomness: per ping `Rng(seed, StreamId(name), ping_index)` (encoders), per beam
/// `Rng(seed, StreamId(name + ".beam"), ping_index · 2¹⁶ + beam)`: the received envelope's draws in range-sample
/// order (echo_detection.h), then the beam's dropout and outlier draws, so a ping is identical on any thread
/// count.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "render/ray_scene.h"
#include "sensors/mbes/acoustics.h"
#include "sensors/mbes/echo_detection.h"
#include "sensors/mbes/mbes_config.h"
#include "sensors/mbes/pan_tilt.h"
#include "sensors/mbes/sound_speed_profile.h"
#include "sim/parallel_for.h"
#include "sim/records.h"
#include "sim/rng.h"
#include "sim/time.h"

namespace seatwin::sensors::mbes {

/// Where the multibeam (or the PTU base) sits on the vehicle: the truth and what the vehicle believes
/// (calib/nominal.json). Their difference is a misalignment processing does not know.
struct MbesMount {
  sim::PoseVec X_BS_true = sim::PoseVec::Zero();
  sim::PoseVec X_BS_nominal = sim::PoseVec::Zero();
};

/// The evolving state of one multibeam (owned by the run loop).
struct MbesState {
  PanTiltState pan_tilt{};
  std::uint64_t pings = 0;  ///< pings sampled so far
  bool operator==(const MbesState&) const = default;
};

/// One ping: the record the estimator reads and its truth.
struct MbesOutput {
  sim::MbesPing ping;
  sim::MbesPingTruth truth;
};

/// A ping after its sequential part (BeginPing): the vehicle's truth at the ping and the pan-and-tilt state
/// advanced to it. Everything else about the ping depends only on this, the model and the scene, so
/// `TracePing` may run later and on any thread (pings of one run traced out of order stay identical).
struct MbesPingRequest {
  sim::TrajectorySample truth;  ///< true vehicle state at the ping
  PanTiltState pan_tilt{};      ///< true and encoder PTU angles at the ping
  std::uint64_t seed = 0;
  std::uint64_t ping_index = 0;
};

/// Per-ping counters for the run report (no printing in the library).
struct MbesPingStats {
  std::size_t rays_traced = 0;  ///< ray queries issued (segments × rays)
  std::size_t valid_beams = 0;
  std::size_t outliers = 0;
};

class MbesModel {
  struct Scratch;  // per-thread tracing buffers (defined in mbes.cpp)

 public:
  /// @throws sim::InputError when `config.Validate(key_prefix)` fails.
  MbesModel(const MbesConfig& config, const MbesMount& mount, std::string name = "mbes",
            const std::string& key_prefix = "sensors.mbes");

  /// Simulates the ping at truth.t_ns (index `ping_index`) and advances `state` (pan-and-tilt, counter).
  /// The beams are traced and processed on `pool`'s threads (the caller's pool; one `Run` at a time);
  /// the result does not depend on its thread count. Scratch is owned by the call.
  /// @pre state != nullptr
  MbesOutput Sample(const render::RayScene& scene, const sim::TrajectorySample& truth, MbesState* state,
                    std::uint64_t seed, std::uint64_t ping_index, sim::WorkerPool& pool,
                    MbesPingStats* stats = nullptr) const;

  /// `Sample` on `threads` threads: 1 traces on the calling thread; more start a pool for this call alone
  /// (for one-off pings; a caller that pings repeatedly keeps its own `sim::WorkerPool`).
  /// @pre state != nullptr; threads ≥ 1.
  MbesOutput Sample(const render::RayScene& scene, const sim::TrajectorySample& truth, MbesState* state,
                    std::uint64_t seed, std::uint64_t ping_index, int threads, MbesPingStats* stats = nullptr) const;

  /// The sequential part of `Sample`: advances `state` (pan-and-tilt from `Rng(seed, StreamId(name),
  /// ping_index)`, the ping counter) and returns what `TracePing` needs.
  /// @pre state != nullptr
  MbesPingRequest BeginPing(const sim::TrajectorySample& truth, MbesState* state, std::uint64_t seed,
                            std::uint64_t ping_index) const;

  /// The rest of `Sample`: traces and processes the ping's beams on `pool`'s threads, with per-thread
  /// scratch owned by this call. `Sample` = `TracePing(BeginPing(...))`.
  MbesOutput TracePing(const render::RayScene& scene, const MbesPingRequest& request, sim::WorkerPool& pool,
                       MbesPingStats* stats = nullptr) const;

  /// Buffers for tracing a ping on the calling thread alone (one per thread that traces concurrently),
  /// reused from ping to ping.
  class Workspace {
   public:
    Workspace();
    ~Workspace();
    Workspace(Workspace&&) noexcept;
    Workspace& operator=(Workspace&&) noexcept;

   private:
    friend class MbesModel;
    std::unique_ptr<Scratch> scratch_;
    std::vector<double> mu_lin_;
  };

  /// `TracePing` on the calling thread with `workspace`'s buffers; safe to call concurrently with other
  /// workspaces (the model is only read, it holds no mutable state). Same output as the pooled overload
  /// for any thread count.
  /// @pre workspace != nullptr
  MbesOutput TracePing(const render::RayScene& scene, const MbesPingRequest& request, Workspace* workspace,
                       MbesPingStats* stats = nullptr) const;

  /// The received envelope of beam `beam` of a ping (what its detection sees: a water-column view), traced on
  /// the calling thread with the same draws as in `TracePing`; no bins when no sub-ray hits inside the gate.
  /// @pre physical mode; 0 ≤ beam < beam_count.
  Envelope ReceivedEnvelope(const render::RayScene& scene, const MbesPingRequest& request, int beam) const;

  /// The ping times t_k = t0 + k / ping_rate_hz.
  sim::Schedule PingSchedule(sim::TimeNs t0_ns = 0) const { return sim::Schedule(config_.ping_rate_hz, t0_ns); }

  /// The true sensor pose in W for a vehicle pose and true PTU angles.
  Eigen::Isometry3d TrueSensorPose(const sim::PoseVec& X_WB, double pan_rad, double tilt_rad) const;

  /// The first-segment rays of every sub-ray of a ping from X_WS, in tracing order (beam-major), with
  /// t_max the path-length limit: what `seatwin bench mbes` traces raw as the baseline.
  void LaunchRays(const Eigen::Isometry3d& X_WS, std::vector<render::Ray>* rays) const;

  const MbesConfig& config() const { return config_; }
  /// The true and the nominal mount (the PTU base on a pan-and-tilt unit).
  const MbesMount& mount() const { return mount_; }
  const std::string& name() const { return name_; }
  const SoundSpeedProfile& profile() const { return profile_; }
  /// β_i (rad), i = 0 … beam_count − 1, port (negative) to starboard.
  const std::vector<double>& beam_angles_rad() const { return beam_angle_; }
  /// Beams per block: the beams whose rays go to the tracer in one `IntersectBatch` call (the unit the
  /// pooled `TracePing` hands to its threads).
  static std::size_t beams_per_block();
  /// Sub-rays traced per beam (1 in level 0).
  int subrays_per_beam() const { return subrays_; }
  /// Receive −3 dB width of beam i (rad), widened off broadside when configured.
  double beamwidth_across_rad(int beam) const;
  /// Integrated two-way pattern Ψ_tx·Ψ_rx (sr) of beam i over the sub-ray window (closed form of A).
  double equivalent_solid_angle_sr(int beam) const;

 private:
  // the sub-ray grid: per beam the across-track cells (offset u, sin and cos of β + u, receive pattern × Δu),
  // shared along-track cells (sin and cos of v, transmit pattern × Δv); sub-ray j = a·nb + b
  struct Across {
    double u_rad, sin_bu, cos_bu, weight;
  };
  struct Along {
    double sin_v, cos_v, weight;
  };
  struct PingContext;
  struct PathEnd;     // the end of one acoustic path (mbes.cpp)
  struct BeamReport;  // one beam's reported range, σ and level (mbes.cpp)
  // the per-ping context and the output records sized for the beams (no beam processed yet)
  void PreparePing(const render::RayScene& scene, const MbesPingRequest& request, std::vector<double>* mu_lin,
                   PingContext* ping, MbesOutput* out) const;
  // one block of beams [beam_begin, beam_end): launch, trace, then each beam's steps (docs/mbes.md "Model")
  void ProcessBlock(const render::RayScene& scene, const PingContext& ping, std::size_t beam_begin,
                    std::size_t beam_end, Scratch* scratch, MbesOutput* out) const;
  // §1–2: the block's sub-rays from the true sensor pose, traced through the layered water
  void LaunchBlock(const PingContext& ping, std::size_t beam_begin, std::size_t beams, Scratch* scratch) const;
  void TracePaths(const render::RayScene& scene, Scratch* scratch) const;
  PathEnd PathOf(const Scratch& scratch, std::size_t j) const;
  // the per-beam truth: the end of the beam axis's true (bent) path and the chord to it
  void WriteAxisTruth(const PingContext& ping, std::size_t beam_begin, std::size_t beams, const Scratch& scratch,
                      MbesOutput* out) const;
  // level 0: the axis path with Gaussian range noise and the sonar-equation level at the axis
  BeamReport Level0Beam(const PingContext& ping, const Scratch& scratch, std::size_t b, std::size_t beam,
                        sim::Rng* rng) const;
  // physical mode, §3–6: the received envelope, detection, reported range and σ
  BeamReport PhysicalBeam(const PingContext& ping, std::size_t b, std::size_t beam, sim::Rng* rng,
                          Scratch* scratch) const;
  // §3–5: block beam b's scatterers, its mean envelope and the received one (into scratch->envelope)
  void BeamEnvelope(const PingContext& ping, std::size_t b, std::size_t beam, sim::Rng* rng, Scratch* scratch) const;
  DetectionParams BeamDetection(const PingContext& ping, std::size_t beam) const;
  // §4: the sub-rays of block beam b whose paths end on the scene inside the range gate (their count)
  std::size_t GatherSubrayHits(const PingContext& ping, std::size_t b, Scratch* scratch) const;
  // §3–4: the sonar equation and the patch's range extent for each gathered sub-ray
  void SonarEquationScatterers(const PingContext& ping, std::size_t beam, std::size_t hits, Scratch* scratch) const;
  // §8: random dropouts and outliers
  void ApplyFaults(sim::Rng* rng, BeamReport* report, Scratch* scratch) const;
  // §7: processing geometry (straight beam or the true profile) and the record's fields
  void WriteBeam(const PingContext& ping, std::size_t beam, const BeamReport& report, MbesOutput* out) const;

  MbesConfig config_;
  MbesMount mount_;
  std::string name_;
  std::uint64_t beam_stream_ = 0;  // StreamId(name + ".beam")
  SoundSpeedProfile profile_;
  BeamPattern pattern_;
  int subrays_ = 1;
  int na_ = 1, nb_ = 1;
  double dv_ = 0.0;          // along-track sub-ray spacing
  double max_path_m_ = 0.0;  // path-length limit of a sub-ray (max range at the fastest speed)
  std::vector<double> beam_angle_;
  std::vector<double> beam_du_;                                     // across-track sub-ray spacing per beam
  std::vector<Across> across_;                                      // beam-major, na_ per beam
  std::vector<Along> along_;                                        // nb_
  std::vector<std::pair<std::uint32_t, std::uint32_t>> subray_ab_;  // sub-ray j = a·nb_ + b → (a, b)
  std::vector<double> psi_sr_;
  std::vector<Eigen::Vector3d> axis_S_;   // beam axis d_S(β_i) per beam
  std::vector<double> phase_window_rad_;  // phase-fit window per beam
  std::vector<double> phase_per_angle_;   // κ = 2πa/λ per beam (split-aperture phase per rad of angle)
  double sl_lin_ = 0.0;                   // 10^(SL/10)
};

}  // namespace seatwin::sensors::mbes
