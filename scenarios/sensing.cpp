#include "scenarios/sensing.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "sim/assert.h"
#include "sim/byte_sink.h"
#include "sim/csv.h"
#include "sim/ply.h"

namespace seatwin::scenarios {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

constexpr const char* kPoseCols = "x_WS_m,y_WS_m,z_WS_m,roll_WS_rad,pitch_WS_rad,yaw_WS_rad";

}  // namespace

SensorSuite::SensorSuite(const SensorsConfig& config, std::uint64_t seed) : config_(config), seed_(seed) {
  config_.Validate();
  if (config_.dvl) {
    dvl_.emplace(*config_.dvl, "dvl");
    dvl_state_ = dvl_->InitialState(seed);
  }
  if (config_.ahrs) {
    ahrs_.emplace(*config_.ahrs, "ahrs");
    ahrs_state_ = ahrs_->InitialState(seed);
  }
  if (config_.depth) depth_.emplace(*config_.depth, "depth");
  if (config_.usbl) usbl_.emplace(*config_.usbl, "usbl");
  if (config_.mbes) {
    sensors::mbes::MbesMount mount;
    mount.X_BS_nominal = config_.mbes->X_BS.ToPoseVec();
    mount.X_BS_true = sim::Compound(mount.X_BS_nominal, config_.mbes->X_BS_error.ToPoseVec());
    mbes_ = std::make_unique<sensors::mbes::MbesModel>(config_.mbes->model, mount, "mbes", "sensors.mbes");
  }
}

void SensorSuite::SampleDue(const sim::TrajectorySample& x, const render::RayScene* scene, int threads,
                            sim::Diagnostics* diagnostics) {
  const sim::TimeNs t = x.t_ns;
  has_scene_ = scene != nullptr;
  // navigation sensors, each on its own schedule
  if (dvl_ && scene) {
    const sim::Schedule s = dvl_->schedule();
    while (s.TickTime(next_dvl_) <= t) {
      const auto m = dvl_->Sample(x, *scene, dvl_state_, seed_, static_cast<std::uint64_t>(next_dvl_));
      if (!m.sample.valid && diagnostics) diagnostics->Warn("dvl.no_bottom_lock", "t=" + sim::FormatSeconds(t));
      dvl_samples_.push_back(m.sample);
      dvl_truth_.push_back(m.truth);
      ++next_dvl_;
    }
  }
  if (ahrs_) {
    const sim::Schedule s = ahrs_->schedule();
    while (s.TickTime(next_ahrs_) <= t) {
      const auto m = ahrs_->Sample(x, &ahrs_state_, seed_, static_cast<std::uint64_t>(next_ahrs_));
      ahrs_samples_.push_back(m.sample);
      ahrs_truth_.push_back(m.truth);
      ++next_ahrs_;
    }
  }
  if (depth_) {
    const sim::Schedule s = depth_->schedule();
    while (s.TickTime(next_depth_) <= t) {
      const auto m = depth_->Sample(x, depth_state_, seed_, static_cast<std::uint64_t>(next_depth_));
      depth_samples_.push_back(m.sample);
      depth_truth_.push_back(m.truth);
      ++next_depth_;
    }
  }
  if (usbl_) {
    const sim::Schedule s = usbl_->schedule();
    while (s.TickTime(next_usbl_) <= t) {
      const auto m = usbl_->Sample(x, scene, usbl_state_, seed_, static_cast<std::uint64_t>(next_usbl_));
      usbl_fixes_.push_back(m.fix);
      usbl_truth_.push_back(m.truth);
      ++next_usbl_;
    }
  }
  // the multibeam: each ping started here in order, traced on the pipeline's threads
  if (mbes_ && scene) {
    if (!pipeline_) pipeline_ = std::make_unique<sensors::mbes::PingPipeline>(*mbes_, *scene, threads);
    SEATWIN_DEMAND(pipeline_->threads() == threads);
    const sim::Schedule s = mbes_->PingSchedule();
    while (s.TickTime(next_mbes_) <= t) {
      pipeline_->Submit(mbes_->BeginPing(x, &mbes_state_, seed_, static_cast<std::uint64_t>(next_mbes_)));
      in_flight_t_ns_.push_back(x.t_ns);
      ++next_mbes_;
    }
    CollectPings(/*wait=*/false, diagnostics);
  }
}

void SensorSuite::FinishSampling(sim::Diagnostics* diagnostics) {
  CollectPings(/*wait=*/true, diagnostics);
  finished_ = true;
}

void SensorSuite::CollectPings(bool wait, sim::Diagnostics* diagnostics) {
  if (!pipeline_) return;
  std::vector<sensors::mbes::TracedPing> ready;
  if (wait)
    pipeline_->Finish(&ready);
  else
    pipeline_->TakeReady(&ready);
  // in ping order: counters, warnings, records
  for (auto& r : ready) {
    rays_traced_ += r.stats.rays_traced;
    if (r.stats.valid_beams == 0 && diagnostics)
      diagnostics->Warn("mbes.empty_ping", "t=" + sim::FormatSeconds(r.output.truth.t_ns));
    pings_.push_back(std::move(r.output.ping));
    in_flight_t_ns_.pop_front();
    ping_truths_.push_back(std::move(r.output.truth));
  }
  if (wait) pipeline_.reset();
}

std::size_t SensorSuite::new_records() const {
  return ahrs_samples_.size() - taken_[0] + depth_samples_.size() - taken_[1] + dvl_samples_.size() - taken_[2] +
         usbl_fixes_.size() - taken_[3] + pings_.size() - taken_[4];
}

void SensorSuite::TakeNewRecords(RecordBatch* b) {
  // the new records of each stream
  const auto take = [&](const auto& from, auto* to, std::size_t* taken) {
    to->assign(from.begin() + static_cast<std::ptrdiff_t>(*taken), from.end());
    *taken = from.size();
  };
  take(ahrs_samples_, &b->ahrs, &taken_[0]);
  take(depth_samples_, &b->depth, &taken_[1]);
  take(dvl_samples_, &b->dvl, &taken_[2]);
  take(usbl_fixes_, &b->usbl, &taken_[3]);
  take(pings_, &b->pings, &taken_[4]);
  // the watermarks: the next tick's time plus the stamp's latency (pings: the oldest still in flight)
  b->t_min_ns.fill(kNeverNs);
  if (finished_) return;
  const auto next_stamp = [](const sim::Schedule& s, std::int64_t next, double latency_s) {
    return s.TickTime(next) + sim::SecondsToNs(latency_s);
  };
  if (ahrs_) b->t_min_ns[0] = next_stamp(ahrs_->schedule(), next_ahrs_, config_.ahrs->latency_s);
  if (depth_) b->t_min_ns[1] = next_stamp(depth_->schedule(), next_depth_, config_.depth->latency_s);
  if (dvl_ && has_scene_) b->t_min_ns[2] = next_stamp(dvl_->schedule(), next_dvl_, config_.dvl->latency_s);
  if (usbl_) b->t_min_ns[3] = next_stamp(usbl_->schedule(), next_usbl_, config_.usbl->latency_s);
  if (mbes_ && has_scene_) {
    const sim::TimeNs latency_ns = sim::SecondsToNs(config_.mbes->model.latency_s);
    b->t_min_ns[4] = in_flight_t_ns_.empty() ? mbes_->PingSchedule().TickTime(next_mbes_) + latency_ns
                                             : in_flight_t_ns_.front() + latency_ns;
  }
}

sim::NominalCalibration SensorSuite::NominalCalibration() const {
  sim::NominalCalibration c;
  if (config_.dvl) {
    const auto& d = *config_.dvl;
    c.X_BS["dvl"] = d.X_BS.ToPoseVec();
    // body-velocity 1σ from the per-beam σ at survey speed (~0.5 m/s) through the Janus geometry
    const double beam_sigma = d.velocity_sigma_mps + d.velocity_sigma_fraction * 0.5 + d.beam_bias_sigma_mps;
    c.noise["dvl"]["velocity_mps"] = beam_sigma / (std::sqrt(2.0) * std::sin(d.beam_angle_deg * kDeg));
  }
  if (config_.ahrs) {
    const auto& a = *config_.ahrs;
    c.X_BS["ahrs"] = a.X_BS.ToPoseVec();
    const double rp = std::hypot(a.roll_pitch_sigma_deg, a.roll_pitch_bias_sigma_deg) * kDeg;
    c.noise["ahrs"]["roll_rad"] = rp;
    c.noise["ahrs"]["pitch_rad"] = rp;
    c.noise["ahrs"]["yaw_rad"] = std::hypot(a.heading_sigma_deg, a.heading_bias_sigma_deg) * kDeg;
    c.noise["ahrs"]["heading_random_walk_rad_per_sqrt_s"] = a.heading_random_walk_deg_per_sqrt_s * kDeg;
    c.noise["ahrs"]["rate_radps"] = std::hypot(a.angular_rate_sigma_dps, a.angular_rate_bias_sigma_dps) * kDeg;
  }
  if (config_.depth) {
    const auto& d = *config_.depth;
    c.X_BS["depth"] = d.X_BS.ToPoseVec();
    c.noise["depth"]["depth_m"] = std::max(1e-3, d.pressure_sigma_pa / (d.assumed_density_kgm3 * d.gravity_mps2));
  }
  if (config_.usbl) {
    const auto& u = *config_.usbl;
    c.X_BS["usbl"] = sim::MakePose(u.r_BT_B_m.x(), u.r_BT_B_m.y(), u.r_BT_B_m.z(), 0, 0, 0);
    c.noise["usbl"]["range_sigma_m"] = u.range_sigma_m;
    c.noise["usbl"]["range_sigma_fraction"] = u.range_sigma_fraction;
    c.noise["usbl"]["bearing_rad"] = u.bearing_sigma_deg * kDeg;
    c.noise["usbl"]["latency_s"] = u.latency_s;
    c.noise["usbl"]["elevation_rad"] = u.elevation_sigma_deg * kDeg;
    c.noise["usbl"]["transceiver_x_W_m"] = u.transceiver_W_m.x();
    c.noise["usbl"]["transceiver_y_W_m"] = u.transceiver_W_m.y();
    c.noise["usbl"]["transceiver_z_W_m"] = u.transceiver_W_m.z();
  }
  c.initial_position_W_m = initial_position_W_m_;
  if (config_.mbes) {
    c.X_BS["mbes"] = config_.mbes->X_BS.ToPoseVec();  // nominal: the misalignment is not known
    c.assumed_sound_speed_mps = config_.mbes->model.assumed_sound_speed_mps;
  }
  return c;
}

sim::Dataset SensorSuite::AsDataset() const {
  sim::Dataset d;
  d.calib = NominalCalibration();
  d.dvl = dvl_samples_;
  d.ahrs = ahrs_samples_;
  d.depth = depth_samples_;
  d.usbl = usbl_fixes_;
  d.pings = pings_;
  return d;
}

void SensorSuite::Write(const sim::RunDirectory& run, std::vector<std::string>* streams) const {
  const auto put = [&](const std::string& rel, const std::string& content) {
    run.WriteText(rel, content);
    streams->push_back(rel);
  };
  put("calib/nominal.json", sim::NominalCalibrationToJson(NominalCalibration()));
  if (dvl_) {
    put("sensors/dvl/dvl.csv", sim::DvlToCsv(dvl_samples_));
    sim::CsvWriter w(std::string("t_s,index,") + kPoseCols +
                     ",vx_S_mps,vy_S_mps,vz_S_mps,altitude_valid,altitude_m,r0_m,r1_m,r2_m,r3_m,obj0,obj1,obj2,obj3");
    for (const auto& t : dvl_truth_) {
      w.Time(t.t_ns).Int(static_cast<long long>(t.index)).Pose(t.X_WS).Vec3(t.v_S).Int(t.altitude_valid).Num(t.altitude_m);
      for (double v : t.range_m) w.Num(v);
      for (int id : t.object_id) w.Int(id);
      w.EndRow();
    }
    put("truth/dvl_truth.csv", w.str());
  }
  if (ahrs_) {
    put("sensors/ahrs/ahrs.csv", sim::AhrsToCsv(ahrs_samples_));
    sim::CsvWriter w(std::string("t_s,index,") + kPoseCols +
                     ",roll_rad,pitch_rad,yaw_rad,wx_S_radps,wy_S_radps,wz_S_radps,heading_walk_rad");
    for (const auto& t : ahrs_truth_)
      w.Time(t.t_ns).Int(static_cast<long long>(t.index)).Pose(t.X_WS).Vec3(t.rpy_rad).Vec3(t.w_S_radps)
          .Num(t.heading_walk_rad).EndRow();
    put("truth/ahrs_truth.csv", w.str());
  }
  if (depth_) {
    put("sensors/depth/depth.csv", sim::DepthToCsv(depth_samples_));
    sim::CsvWriter w(std::string("t_s,index,") + kPoseCols + ",depth_m,pressure_pa");
    for (const auto& t : depth_truth_)
      w.Time(t.t_ns).Int(static_cast<long long>(t.index)).Pose(t.X_WS).Num(t.depth_m).Num(t.pressure_pa).EndRow();
    put("truth/depth_truth.csv", w.str());
  }
  if (usbl_) {
    put("sensors/usbl/usbl.csv", sim::UsblToCsv(usbl_fixes_));
    sim::CsvWriter w("t_s,index,x_WT_m,y_WT_m,z_WT_m,slant_range_m,bearing_rad,elevation_rad,occluded,dropped,outlier");
    for (const auto& t : usbl_truth_)
      w.Time(t.t_ns).Int(static_cast<long long>(t.index)).Vec3(t.p_WT).Num(t.slant_range_m).Num(t.bearing_rad)
          .Num(t.elevation_rad).Int(t.occluded).Int(t.dropped).Int(t.outlier).EndRow();
    put("truth/usbl_truth.csv", w.str());
  }
  if (mbes_) {
    // the bulk streams go straight to their files (a survey's pings are gigabytes as text)
    const auto stream = [&](const std::string& rel, const auto& write) {
      sim::FileSink out(run.Path(rel));
      write(&out);
      out.Close();
      streams->push_back(rel);
    };
    stream("sensors/mbes/pings.bin", [&](sim::ByteSink* out) { sim::WritePingsBinary(pings_, out); });
    stream("truth/mbes_truth.bin", [&](sim::ByteSink* out) { sim::WritePingTruthsBinary(ping_truths_, out); });
    // a viewable cloud: each valid beam's measured point placed with the TRUE vehicle and mount pose (so it
    // shows the sensor's own errors only), beside its true hit point and its uncertainty; row by row
    std::size_t valid = 0;
    for (const auto& p : pings_)
      for (std::uint8_t v : p.valid) valid += v != 0;
    stream("sensors/mbes/pings.ply", [&](sim::ByteSink* out) {
      sim::PlyRowWriter ply(out,
                            {"x", "y", "z", "true_x", "true_y", "true_z", "range_m", "sigma_range_m",
                             "sigma_angle_rad", "intensity_db"},
                            {"ping", "beam", "object_id"}, valid,
                            {"seatwin multibeam returns in W (NED, m), placed with the true pose",
                             "true_* = true hit of the beam axis; sigma_* = reported 1-sigma"});
      // (a fan's beam angles repeat from ping to ping: their sin/cos are kept while they do)
      std::vector<float> angle;
      std::vector<double> sin_b, cos_b;
      for (std::size_t k = 0; k < pings_.size(); ++k) {
        const auto& p = pings_[k];
        const auto& tr = ping_truths_[k];
        if (p.beam_angle_rad != angle) {
          angle = p.beam_angle_rad;
          sin_b.resize(angle.size()), cos_b.resize(angle.size());
          for (std::size_t i = 0; i < angle.size(); ++i)
            sin_b[i] = std::sin(static_cast<double>(angle[i])), cos_b[i] = std::cos(static_cast<double>(angle[i]));
        }
        Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();
        X_BS.linear() = tr.q_BS.normalized().toRotationMatrix();
        X_BS.translation() = tr.p_BS_B;
        const Eigen::Isometry3d X_WS = sim::ToIsometry(tr.X_WB) * X_BS;
        for (std::size_t i = 0; i < p.beam_count(); ++i) {
          if (!p.valid[i]) continue;
          const Eigen::Vector3d q = X_WS * (p.range_m[i] * Eigen::Vector3d(0, sin_b[i], cos_b[i]));
          const float f[10] = {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()),
                               tr.hit_W[i].x(), tr.hit_W[i].y(), tr.hit_W[i].z(), p.range_m[i],
                               p.sigma_range_m[i], p.sigma_angle_rad[i], p.intensity_db[i]};
          const std::int32_t n[3] = {static_cast<std::int32_t>(p.ping_index), static_cast<std::int32_t>(i),
                                     tr.object_id[i]};
          ply.Row(f, n);
        }
      }
      ply.Finish();
    });
  }
}

}  // namespace seatwin::scenarios
