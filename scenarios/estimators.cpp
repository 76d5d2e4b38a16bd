#include "scenarios/estimators.h"

#include <algorithm>
#include <array>
#include <functional>

#include "scenarios/online_estimator.h"
#include "scenarios/scenario.h"
#include "slam/pose_graph.h"

namespace seatwin::scenarios {

namespace {

// one stream of a dataset: its size, the time stamp of record i and record i as a sim::Record
struct Stream {
  std::size_t size = 0;
  std::function<sim::TimeNs(std::size_t)> t_ns;
  std::function<sim::Record(std::size_t)> record;
  std::vector<sim::TimeNs> suffix{kNeverNs};  // every record from index i on has t ≥ suffix[i]
};

template <class T>
Stream StreamOf(const std::vector<T>& records) {
  Stream s;
  s.size = records.size();
  s.t_ns = [&records](std::size_t i) { return records[i].t_ns; };
  s.record = [&records](std::size_t i) { return sim::Record(records[i]); };
  // (its watermark once record i − 1 is in)
  s.suffix.assign(records.size() + 1, kNeverNs);
  for (std::size_t i = records.size(); i-- > 0;) s.suffix[i] = std::min(s.suffix[i + 1], records[i].t_ns);
  return s;
}

// the dataset's streams by kind (a sim::Dataset holds no GPS fixes or laser stripes: those stay empty)
std::array<Stream, kRecordKinds> StreamsOf(const sim::Dataset& data) {
  std::array<Stream, kRecordKinds> s;
  s[static_cast<std::size_t>(RecordKind::kAhrs)] = StreamOf(data.ahrs);
  s[static_cast<std::size_t>(RecordKind::kDepth)] = StreamOf(data.depth);
  s[static_cast<std::size_t>(RecordKind::kDvl)] = StreamOf(data.dvl);
  s[static_cast<std::size_t>(RecordKind::kUsbl)] = StreamOf(data.usbl);
  s[static_cast<std::size_t>(RecordKind::kPing)] = StreamOf(data.pings);
  return s;
}

}  // namespace

EstimatorConfig EstimatorConfigFrom(const SlamSection& s, bool pan_tilt) {
  EstimatorConfig c;
  // the tuned defaults of slam/pose_slam.h, then the scenario's overrides
  c.slam = pan_tilt ? slam::PoseSlamConfig::RecommendedPanTilt() : slam::PoseSlamConfig::Recommended25D();
  // pICP's covariance scaled by its fit's a-posteriori variance factor (slam/picp.h; docs/slam.md "The a-posteriori
  // variance factor": on the full reference surveys the SLAM no longer loses to DR where clouds disagree)
  c.slam.picp.residual_variance_factor = true;
  c.run_slam = s.enabled;
  c.pan_tilt = pan_tilt;
  c.submap.min_size_m = s.submap_min_size_m;
  c.submap.max_size_m = s.submap_max_size_m;
  c.slam.overlap_fraction = s.overlap_fraction;
  c.slam.gate_probability = s.gate_probability;
  c.slam.drift_sigma_fraction = s.drift_sigma_fraction;
  if (s.augmentation_noise_scale) c.slam.augmentation_noise_scale = *s.augmentation_noise_scale;
  if (s.registration_covariance_scale) c.slam.registration_covariance_scale = *s.registration_covariance_scale;
  c.chain_heading = s.chain_heading;
  if (s.update_roll_pitch) c.slam.update_roll_pitch = *s.update_roll_pitch;
  if (s.min_index_gap) c.slam.min_index_gap = *s.min_index_gap;
  if (s.navigation_floor) c.slam.navigation_floor = *s.navigation_floor;
  if (s.frame_anchor) c.slam.frame_anchor = *s.frame_anchor;
  if (s.direction_gate) c.slam.direction_gate = *s.direction_gate;
  if (s.picp.degeneracy_ratio) c.slam.picp.degeneracy_ratio = *s.picp.degeneracy_ratio;
  if (s.picp.max_iterations) c.slam.picp.max_iterations = *s.picp.max_iterations;
  if (s.picp.point_to_point_min_sigma_m) c.slam.picp.point_to_point_min_sigma_m = *s.picp.point_to_point_min_sigma_m;
  if (s.picp.robust_scale_m) c.slam.picp.robust_scale_m = *s.picp.robust_scale_m;
  if (s.picp.estimate_rotation) c.slam.picp.estimate_rotation = *s.picp.estimate_rotation;
  if (s.picp.residual_variance_factor) c.slam.picp.residual_variance_factor = *s.picp.residual_variance_factor;
  c.backend = s.backend == "graph" ? SlamBackend::kGraph : SlamBackend::kEkf;
  c.estimate_roll_bias = s.estimate_roll_bias;
  c.roll_bias_rounds = s.roll_bias_rounds;
  c.blend_corrections = s.blend_corrections;
  c.slam.degenerate_policy = s.degenerate_policy == "skip" ? slam::DegeneratePolicy::kSkip
                                                           : slam::DegeneratePolicy::kSubspace;
  return c;
}

CorrectedSubmaps CorrectedSubmapsOf(const slam::PoseSlam& slam, const std::vector<slam::Submap>& submaps,
                                    const EstimatorConfig& config) {
  CorrectedSubmaps out;
  for (std::size_t i = 0; i < slam.size(); ++i) out.P.push_back(slam.covariance(i));
  if (config.backend == SlamBackend::kEkf || slam.size() == 0) {
    out.X_WI = out.X_WI_map = slam.poses();
    return out;
  }
  slam::PoseGraphConfig graph;
  graph.estimate_roll_bias = config.estimate_roll_bias;
  slam::PoseGraph::Result r;
  if (config.estimate_roll_bias && config.roll_bias_rounds > 0) {
    slam::RollBiasAlternationConfig rounds;
    rounds.max_rounds = config.roll_bias_rounds;
    rounds.p_BS_B_m = config.mbes_p_BS_B_m;
    slam::RollBiasAlternation a = slam::SolveRollBiasAlternating(slam, submaps, slam.config(), graph, rounds);
    r = std::move(a.result);
    out.roll_bias_rounds = static_cast<int>(a.roll_bias_steps_rad.size()) - 1;
    out.P = std::move(a.ekf_covariances);
    out.registrations = std::move(a.registrations);
  } else {
    r = slam::PoseGraphOf(slam).Solve(graph);
  }
  out.X_WI = std::move(r.poses);
  if (r.covariances.size() == out.X_WI.size()) out.P = std::move(r.covariances);
  out.roll_bias_rad = r.roll_bias_rad;
  out.roll_bias_sigma_rad = r.roll_bias_sigma_rad;
  out.X_WI_map = out.X_WI;  // the clouds are turned ping by ping (slam::RolledSubmap) before they are placed
  return out;
}

EstimatorOutputs RunEstimators(const sim::Dataset& data, const EstimatorConfig& config) {
  // the online estimator, fed from the whole dataset: the streams interleaved by their next time stamp,
  // each stream's watermark the smallest time stamp of its records still to come
  OnlineEstimator est(data.calib, config, /*usbl_expected=*/!data.usbl.empty());
  const std::array<Stream, kRecordKinds> streams = StreamsOf(data);
  std::array<std::size_t, kRecordKinds> next{};
  for (std::size_t k = 0; k < kRecordKinds; ++k) est.Advance(static_cast<RecordKind>(k), streams[k].suffix[0]);
  for (;;) {
    // the stream whose next record is earliest (the lower kind on a tie)
    std::size_t best = kRecordKinds;
    for (std::size_t k = 0; k < kRecordKinds; ++k)
      if (next[k] < streams[k].size &&
          (best == kRecordKinds || streams[k].t_ns(next[k]) < streams[best].t_ns(next[best])))
        best = k;
    if (best == kRecordKinds) break;
    const std::size_t i = next[best]++;
    est.Add(streams[best].record(i));
    est.Advance(static_cast<RecordKind>(best), streams[best].suffix[i + 1]);
    est.ProcessReleased();
    while (est.StepSlam()) {
    }
  }
  est.CloseAll();
  est.FinishDeadReckoning();
  est.FinishSlam();
  return est.TakeOutputs();
}

}  // namespace seatwin::scenarios
