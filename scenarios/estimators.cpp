#include "scenarios/estimators.h"

#include <algorithm>
#include <optional>
#include <tuple>

#include "scenarios/scenario.h"
#include "sim/error.h"
#include "slam/usbl_aided.h"

namespace seatwin::scenarios {

namespace {

// one record of the merged measurement stream
struct Event {
  sim::TimeNs t_ns;
  int kind;  // 0 AHRS, 1 depth, 2 DVL, 3 USBL, 4 ping: the order for equal times
  std::size_t index;
};

std::vector<Event> MergeByTime(const sim::Dataset& d) {
  std::vector<Event> e;
  e.reserve(d.ahrs.size() + d.depth.size() + d.dvl.size() + d.usbl.size() + d.pings.size());
  for (std::size_t i = 0; i < d.ahrs.size(); ++i) e.push_back({d.ahrs[i].t_ns, 0, i});
  for (std::size_t i = 0; i < d.depth.size(); ++i) e.push_back({d.depth[i].t_ns, 1, i});
  for (std::size_t i = 0; i < d.dvl.size(); ++i) e.push_back({d.dvl[i].t_ns, 2, i});
  for (std::size_t i = 0; i < d.usbl.size(); ++i) e.push_back({d.usbl[i].t_ns, 3, i});
  for (std::size_t i = 0; i < d.pings.size(); ++i) e.push_back({d.pings[i].t_ns, 4, i});
  std::stable_sort(e.begin(), e.end(), [](const Event& a, const Event& b) {
    return std::tie(a.t_ns, a.kind, a.index) < std::tie(b.t_ns, b.kind, b.index);
  });
  return e;
}

sim::TrajectorySample Sample(sim::TimeNs t, const sim::PoseVec& X) {
  sim::TrajectorySample s;
  s.t_ns = t;
  s.X_WB = X;
  return s;
}

// the points of a submap placed in W with a pose of its frame I
void AppendMap(const slam::Submap& s, const sim::PoseVec& X_WI, int id, MapCloud* map) {
  const Eigen::Isometry3d T = sim::ToIsometry(X_WI);
  for (const auto& p : s.points.points) {
    map->p_W.push_back(T * p);
    map->submap_id.push_back(id);
  }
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
  EstimatorOutputs out;
  // 1 dead reckoning from the nominal calibration, starting at the known launch point
  slam::DrConfig dr_config = slam::DrConfigFromCalibration(data.calib);
  dr_config.initial_xy_m = data.calib.initial_position_W_m.head<2>();
  dr_config.initial_sigma_xy_m = data.calib.initial_position_sigma_m;
  if (const std::string problem = dr_config.Validate(); !problem.empty())
    throw sim::InputError(sim::FileLocation{"calib/nominal.json"}, "dead-reckoning configuration: " + problem);
  slam::SubmapConfig submap_config = config.submap;
  submap_config.close_on_sweep = config.pan_tilt;
  if (const std::string problem = submap_config.Validate(); !problem.empty())
    throw sim::InputError(sim::FileLocation{}, "submap configuration: " + problem);
  slam::DeadReckoningEkf dr(dr_config);
  slam::SubmapBuilder builder(submap_config);
  // the USBL-aided filter: the same dead reckoning, also updated with the fixes (only with a USBL)
  std::optional<slam::UsblAidedFilter> aided;
  if (!data.usbl.empty()) {
    slam::UsblAidedConfig uc = slam::UsblAidedConfigFromCalibration(data.calib);
    uc.dr = dr_config;
    if (const std::string problem = uc.Validate(); !problem.empty())
      throw sim::InputError(sim::FileLocation{"calib/nominal.json"}, "USBL-aided configuration: " + problem);
    aided.emplace(uc);
  }

  // 2 feed every record in time order; at each ping, the displacement o_k goes to the submap builder
  for (const Event& e : MergeByTime(data)) {
    switch (e.kind) {
      case 0:
        dr.Update(data.ahrs[e.index]);
        if (aided) aided->Update(data.ahrs[e.index]);
        break;
      case 1:
        if (dr.initialized()) dr.Update(data.depth[e.index]);
        if (aided && aided->initialized()) aided->Update(data.depth[e.index]);
        break;
      case 2:
        if (dr.initialized()) dr.Update(data.dvl[e.index]);
        if (aided && aided->initialized()) aided->Update(data.dvl[e.index]);
        break;
      case 3:  // USBL: the aided filter only
        if (aided && aided->initialized()) aided->Update(data.usbl[e.index]);
        break;
      case 4: {
        if (!dr.initialized()) break;
        const sim::MbesPing& ping = data.pings[e.index];
        if (aided && aided->initialized()) out.usbl.push_back(Sample(ping.t_ns, aided->OnPing(ping).X_WB));
        const slam::PingDisplacement d = dr.OnPing(ping);
        out.dr.push_back(Sample(d.t_ns, d.X_WB));
        if (auto s = builder.Add(ping, d)) out.submaps.push_back(std::move(*s));
        break;
      }
    }
  }
  if (auto s = builder.Flush()) out.submaps.push_back(std::move(*s));

  // 3 the DR map: every submap with its dead-reckoning pose
  for (std::size_t i = 0; i < out.submaps.size(); ++i)
    AppendMap(out.submaps[i], out.submaps[i].X_WI.mean, static_cast<int>(i), &out.dr_map);

  // 4 the pose-based EKF SLAM over the submap poses (Ch.2 §4): augment, register overlaps, update
  out.slam_X_WI.clear();
  std::vector<sim::Matrix6d> P_slam;
  if (config.run_slam && !out.submaps.empty()) {
    if (const std::string problem = config.slam.Validate(); !problem.empty())
      throw sim::InputError(sim::FileLocation{}, "pose-based SLAM configuration: " + problem);
    slam::PoseSlamConfig slam_config = config.slam;
    // the heading random walk the vehicle believes (its AHRS datasheet, in the nominal calibration)
    if (config.chain_heading)
      if (const auto a = data.calib.noise.find("ahrs"); a != data.calib.noise.end())
        if (const auto rw = a->second.find("heading_random_walk_rad_per_sqrt_s"); rw != a->second.end())
          slam_config.heading_random_walk_rad_per_sqrt_s = rw->second;
    slam::PoseSlam pose_slam(slam_config);
    for (const auto& s : out.submaps) pose_slam.AddSubmap(s);
    out.slam_X_WI = pose_slam.poses();
    for (std::size_t i = 0; i < out.submaps.size(); ++i) P_slam.push_back(pose_slam.covariance(i));
    out.registrations = pose_slam.registrations();
    for (const auto& r : out.registrations) {
      ++out.registrations_attempted;
      out.registrations_accepted += r.accepted ? 1 : 0;
    }
  } else {
    for (const auto& s : out.submaps) {
      out.slam_X_WI.push_back(s.X_WI.mean);
      P_slam.push_back(s.X_WI.cov);
    }
  }
  for (std::size_t i = 0; i < out.submaps.size(); ++i) {
    const auto& s = out.submaps[i];
    out.submap_estimates.push_back({s.id, s.ping_t_ns[s.mp], s.X_WI.mean, out.slam_X_WI[i], P_slam[i]});
  }
  // per-ping poses rebuilt from the corrected submap poses: X_WB,k = X_WI' ⊕ (⊖X_WI ⊕ X_WB,k)
  std::size_t ping = 0;
  for (std::size_t i = 0; i < out.submaps.size(); ++i) {
    const auto& s = out.submaps[i];
    for (std::size_t k = 0; k < s.ping_t_ns.size(); ++k) {
      while (ping < out.dr.size() && out.dr[ping].t_ns < s.ping_t_ns[k]) ++ping;
      if (ping >= out.dr.size()) break;
      const sim::PoseVec X_IB = sim::TailToTail(s.X_WI.mean, out.dr[ping].X_WB);
      out.slam.push_back(Sample(s.ping_t_ns[k], sim::Compound(out.slam_X_WI[i], X_IB)));
    }
    AppendMap(s, out.slam_X_WI[i], static_cast<int>(i), &out.slam_map);
  }
  return out;
}

}  // namespace seatwin::scenarios
