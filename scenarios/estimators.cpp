#include "scenarios/estimators.h"

#include <algorithm>
#include <array>

#include "scenarios/online_estimator.h"
#include "scenarios/scenario.h"

namespace seatwin::scenarios {

namespace {

// every record of a stream from index i on has t ≥ suffix[i] (its watermark once record i − 1 is in)
template <class T>
std::vector<sim::TimeNs> SuffixMinima(const std::vector<T>& records) {
  std::vector<sim::TimeNs> m(records.size() + 1, kNeverNs);
  for (std::size_t i = records.size(); i-- > 0;) m[i] = std::min(m[i + 1], records[i].t_ns);
  return m;
}

}  // namespace

EstimatorConfig EstimatorConfigFrom(const SlamSection& s, bool pan_tilt) {
  EstimatorConfig c;
  // the tuned defaults of slam/pose_slam.h, then the scenario's overrides
  c.slam = pan_tilt ? slam::PoseSlamConfig::RecommendedPanTilt() : slam::PoseSlamConfig::Recommended25D();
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
  if (s.picp.degeneracy_ratio) c.slam.picp.degeneracy_ratio = *s.picp.degeneracy_ratio;
  if (s.picp.max_iterations) c.slam.picp.max_iterations = *s.picp.max_iterations;
  if (s.picp.point_to_point_min_sigma_m)
    c.slam.picp.point_to_point_min_sigma_m = *s.picp.point_to_point_min_sigma_m;
  c.slam.degenerate_policy =
      s.degenerate_policy == "skip" ? slam::DegeneratePolicy::kSkip : slam::DegeneratePolicy::kSubspace;
  return c;
}

EstimatorOutputs RunEstimators(const sim::Dataset& data, const EstimatorConfig& config) {
  // the online estimator, fed from the whole dataset: the streams interleaved by their next time stamp,
  // each stream's watermark the smallest time stamp of its records still to come
  OnlineEstimator est(data.calib, config, /*usbl_expected=*/!data.usbl.empty());
  const std::array<std::vector<sim::TimeNs>, kRecordKinds> suffix = {
      SuffixMinima(data.ahrs), SuffixMinima(data.depth), SuffixMinima(data.dvl), SuffixMinima(data.usbl),
      SuffixMinima(data.pings)};
  const std::array<std::size_t, kRecordKinds> size = {data.ahrs.size(), data.depth.size(), data.dvl.size(),
                                                      data.usbl.size(), data.pings.size()};
  const auto t_of = [&](std::size_t k, std::size_t i) -> sim::TimeNs {
    switch (static_cast<RecordKind>(k)) {
      case RecordKind::kAhrs: return data.ahrs[i].t_ns;
      case RecordKind::kDepth: return data.depth[i].t_ns;
      case RecordKind::kDvl: return data.dvl[i].t_ns;
      case RecordKind::kUsbl: return data.usbl[i].t_ns;
      case RecordKind::kPing: return data.pings[i].t_ns;
    }
    return kNeverNs;
  };
  std::array<std::size_t, kRecordKinds> next{};
  for (std::size_t k = 0; k < kRecordKinds; ++k) est.Advance(static_cast<RecordKind>(k), suffix[k][0]);
  for (;;) {
    // the stream whose next record is earliest (the lower kind on a tie)
    std::size_t best = kRecordKinds;
    for (std::size_t k = 0; k < kRecordKinds; ++k)
      if (next[k] < size[k] && (best == kRecordKinds || t_of(k, next[k]) < t_of(best, next[best]))) best = k;
    if (best == kRecordKinds) break;
    const std::size_t i = next[best]++;
    switch (static_cast<RecordKind>(best)) {
      case RecordKind::kAhrs: est.Add(data.ahrs[i]); break;
      case RecordKind::kDepth: est.Add(data.depth[i]); break;
      case RecordKind::kDvl: est.Add(data.dvl[i]); break;
      case RecordKind::kUsbl: est.Add(data.usbl[i]); break;
      case RecordKind::kPing: est.Add(data.pings[i]); break;
    }
    est.Advance(static_cast<RecordKind>(best), suffix[best][i + 1]);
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
