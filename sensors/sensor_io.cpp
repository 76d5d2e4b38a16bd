#include "sensors/sensor_io.h"

#include <cmath>
#include <numbers>

#include "sim/assert.h"
#include "sim/byte_sink.h"
#include "sim/csv.h"
#include "sim/dataset.h"
#include "sim/ply.h"
#include "sim/sensor_streams.h"

namespace seatwin::sensors {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

constexpr const char* kPoseCols = "x_WS_m,y_WS_m,z_WS_m,roll_WS_rad,pitch_WS_rad,yaw_WS_rad";

// ---- beliefs ----

void Belief(const nav::DvlModel& m, sim::NominalCalibration* c) {
  const auto& d = m.config();
  c->X_BS[m.name()] = d.X_BS.ToPoseVec();
  // body-velocity 1σ at survey speed (~0.5 m/s): the output's horizontal σ (the datasheet figure, which the
  // model meets: DvlModel::OutputSigmaMps) plus the beam bias carried through the Janus geometry
  const double bias_sigma = d.beam_bias_sigma_mps / (std::sqrt(2.0) * std::sin(d.beam_angle_deg * kDeg));
  c->noise[m.name()]["velocity_mps"] = m.OutputSigmaMps(0.5).x() + bias_sigma;
  // the constant part alone (1σ per horizontal body axis, constant over the run): the laser SLAM's bias model
  // (slam::LaserSlamConfig::velocity_bias_sigma_mps, read from here by scenarios::LaserSlamConfigOfRun)
  c->noise[m.name()]["velocity_bias_mps"] = bias_sigma;
}

void Belief(const nav::AhrsModel& m, sim::NominalCalibration* c) {
  const auto& a = m.config();
  auto& n = c->noise[m.name()];
  c->X_BS[m.name()] = a.X_BS.ToPoseVec();
  const double rp = std::hypot(a.roll_pitch_sigma_deg, a.roll_pitch_bias_sigma_deg) * kDeg;
  n["roll_rad"] = rp;
  n["pitch_rad"] = rp;
  n["yaw_rad"] = std::hypot(a.heading_sigma_deg, a.heading_bias_sigma_deg) * kDeg;
  n["heading_random_walk_rad_per_sqrt_s"] = a.heading_random_walk_deg_per_sqrt_s * kDeg;
  n["rate_radps"] = std::hypot(a.angular_rate_sigma_dps, a.angular_rate_bias_sigma_dps) * kDeg;
}

void Belief(const nav::DepthModel& m, sim::NominalCalibration* c) {
  const auto& d = m.config();
  c->X_BS[m.name()] = d.X_BS.ToPoseVec();
  c->noise[m.name()]["depth_m"] = std::max(1e-3, d.pressure_sigma_pa / (d.assumed_density_kgm3 * d.gravity_mps2));
}

void Belief(const nav::UsblModel& m, sim::NominalCalibration* c) {
  const auto& u = m.config();
  auto& n = c->noise[m.name()];
  c->X_BS[m.name()] = sim::MakePose(u.r_BT_B_m.x(), u.r_BT_B_m.y(), u.r_BT_B_m.z(), 0, 0, 0);
  n["range_sigma_m"] = u.range_sigma_m;
  n["range_sigma_fraction"] = u.range_sigma_fraction;
  n["bearing_rad"] = u.bearing_sigma_deg * kDeg;
  n["latency_s"] = u.latency_s;
  n["elevation_rad"] = u.elevation_sigma_deg * kDeg;
  n["transceiver_x_W_m"] = u.transceiver_W_m.x();
  n["transceiver_y_W_m"] = u.transceiver_W_m.y();
  n["transceiver_z_W_m"] = u.transceiver_W_m.z();
}

void Belief(const nav::GpsModel& m, sim::NominalCalibration* c) {
  const auto& g = m.config();
  c->X_BS[m.name()] = sim::MakePose(g.r_BA_B_m.x(), g.r_BA_B_m.y(), g.r_BA_B_m.z(), 0, 0, 0);
  c->noise[m.name()]["horizontal_sigma_m"] = g.horizontal_sigma_m;
  c->noise[m.name()]["latency_s"] = g.latency_s;
}

void Belief(const mbes::MbesModel& m, sim::NominalCalibration* c) {
  c->X_BS[m.name()] = m.mount().X_BS_nominal;  // nominal: the misalignment is not known
  c->assumed_sound_speed_mps = m.config().assumed_sound_speed_mps;
}

void Belief(const laser::LaserStripeModel& m, sim::NominalCalibration* c) {
  c->X_BS[m.name()] = m.mount().X_BC_nominal;
  // the detection noise the scan clouds' covariances assume (the description: calib/laser_scanner.yaml)
  c->noise[m.name()]["column_sigma_px"] = m.sigma_uv_px().x();
  c->noise[m.name()]["row_sigma_px"] = m.sigma_uv_px().y();
}

// ---- files ----

// writes one file of the run and lists it
struct Out {
  const sim::RunDirectory& run;
  std::vector<std::string>* streams;
  void Text(const std::string& rel, const std::string& content) const {
    run.WriteText(rel, content);
    streams->push_back(rel);
  }
  template <class F>
  void Stream(const std::string& rel, const F& write) const {
    sim::FileSink out(run.Path(rel));
    write(&out);
    out.Close();
    streams->push_back(rel);
  }
};

void Write(const nav::DvlModel&, const std::vector<sim::DvlSample>& records, const std::vector<nav::DvlTruth>& truths,
           const Out& out) {
  out.Text("sensors/dvl/dvl.csv", sim::DvlToCsv(records));
  sim::CsvWriter w(std::string("t_s,index,") + kPoseCols +
                   ",vx_S_mps,vy_S_mps,vz_S_mps,altitude_valid,altitude_m,r0_m,r1_m,r2_m,r3_m,obj0,obj1,obj2,obj3");
  for (const auto& t : truths) {
    w.Time(t.t_ns)
        .Int(static_cast<long long>(t.index))
        .Pose(t.X_WS)
        .Vec3(t.v_S)
        .Int(t.altitude_valid)
        .Num(t.altitude_m);
    for (double v : t.range_m) w.Num(v);
    for (int id : t.object_id) w.Int(id);
    w.EndRow();
  }
  out.Text("truth/dvl_truth.csv", w.str());
}

void Write(const nav::AhrsModel&, const std::vector<sim::AhrsSample>& records,
           const std::vector<nav::AhrsTruth>& truths, const Out& out) {
  out.Text("sensors/ahrs/ahrs.csv", sim::AhrsToCsv(records));
  sim::CsvWriter w(std::string("t_s,index,") + kPoseCols +
                   ",roll_rad,pitch_rad,yaw_rad,wx_S_radps,wy_S_radps,wz_S_radps,heading_walk_rad");
  for (const auto& t : truths)
    w.Time(t.t_ns)
        .Int(static_cast<long long>(t.index))
        .Pose(t.X_WS)
        .Vec3(t.rpy_rad)
        .Vec3(t.w_S_radps)
        .Num(t.heading_walk_rad)
        .EndRow();
  out.Text("truth/ahrs_truth.csv", w.str());
}

void Write(const nav::DepthModel&, const std::vector<sim::DepthSample>& records,
           const std::vector<nav::DepthTruth>& truths, const Out& out) {
  out.Text("sensors/depth/depth.csv", sim::DepthToCsv(records));
  sim::CsvWriter w(std::string("t_s,index,") + kPoseCols + ",depth_m,pressure_pa");
  for (const auto& t : truths)
    w.Time(t.t_ns).Int(static_cast<long long>(t.index)).Pose(t.X_WS).Num(t.depth_m).Num(t.pressure_pa).EndRow();
  out.Text("truth/depth_truth.csv", w.str());
}

void Write(const nav::UsblModel&, const std::vector<sim::UsblFix>& records, const std::vector<nav::UsblTruth>& truths,
           const Out& out) {
  out.Text("sensors/usbl/usbl.csv", sim::UsblToCsv(records));
  sim::CsvWriter w("t_s,index,x_WT_m,y_WT_m,z_WT_m,slant_range_m,bearing_rad,elevation_rad,occluded,dropped,outlier");
  for (const auto& t : truths)
    w.Time(t.t_ns)
        .Int(static_cast<long long>(t.index))
        .Vec3(t.p_WT)
        .Num(t.slant_range_m)
        .Num(t.bearing_rad)
        .Num(t.elevation_rad)
        .Int(t.occluded)
        .Int(t.dropped)
        .Int(t.outlier)
        .EndRow();
  out.Text("truth/usbl_truth.csv", w.str());
}

void Write(const nav::GpsModel&, const std::vector<sim::GpsFix>& records, const std::vector<nav::GpsTruth>& truths,
           const Out& out) {
  out.Text("sensors/gps/gps.csv", sim::GpsToCsv(records));
  sim::CsvWriter w("t_s,index,x_WA_m,y_WA_m,z_WA_m,submerged,dropped");
  for (const auto& t : truths)
    w.Time(t.t_ns).Int(static_cast<long long>(t.index)).Vec3(t.p_WA).Int(t.submerged).Int(t.dropped).EndRow();
  out.Text("truth/gps_truth.csv", w.str());
}

// a viewable cloud of the pings: each valid beam's measured point placed with the TRUE vehicle and mount
// pose (so it shows the sensor's own errors only), beside its true hit point and its uncertainty
void WritePingCloud(const std::vector<sim::MbesPing>& pings, const std::vector<sim::MbesPingTruth>& truths,
                    sim::ByteSink* out) {
  std::size_t valid = 0;
  for (const auto& p : pings)
    for (std::uint8_t v : p.valid) valid += v != 0;
  sim::PlyRowWriter ply(
      out, {"x", "y", "z", "true_x", "true_y", "true_z", "range_m", "sigma_range_m", "sigma_angle_rad", "intensity_db"},
      {"ping", "beam", "object_id"}, valid,
      {"seatwin multibeam returns in W (NED, m), placed with the true pose",
       "true_* = true hit of the beam axis; sigma_* = reported 1-sigma"});
  // (a fan's beam angles repeat from ping to ping: their sin/cos are kept while they do)
  std::vector<float> angle;
  std::vector<double> sin_b, cos_b;
  for (std::size_t k = 0; k < pings.size(); ++k) {
    const auto& p = pings[k];
    const auto& tr = truths[k];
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
      const float f[10] = {static_cast<float>(q.x()),
                           static_cast<float>(q.y()),
                           static_cast<float>(q.z()),
                           tr.hit_W[i].x(),
                           tr.hit_W[i].y(),
                           tr.hit_W[i].z(),
                           p.range_m[i],
                           p.sigma_range_m[i],
                           p.sigma_angle_rad[i],
                           p.intensity_db[i]};
      const std::int32_t n[3] = {static_cast<std::int32_t>(p.ping_index), static_cast<std::int32_t>(i),
                                 tr.object_id[i]};
      ply.Row(f, n);
    }
  }
  ply.Finish();
}

void Write(const mbes::MbesModel&, const std::vector<sim::MbesPing>& records,
           const std::vector<sim::MbesPingTruth>& truths, const Out& out) {
  // the bulk streams go straight to their files (a survey's pings are gigabytes as text)
  out.Stream("sensors/mbes/pings.bin", [&](sim::ByteSink* s) { sim::WritePingsBinary(records, s); });
  out.Stream("truth/mbes_truth.bin", [&](sim::ByteSink* s) { sim::WritePingTruthsBinary(truths, s); });
  out.Stream("sensors/mbes/pings.ply", [&](sim::ByteSink* s) { WritePingCloud(records, truths, s); });
}

void Write(const laser::LaserStripeModel&, const std::vector<sim::LaserStripes>& records,
           const std::vector<laser::LaserStripesTruth>& truths, const Out& out) {
  out.Stream("sensors/laser_scanner/stripes.bin", [&](sim::ByteSink* s) { sim::WriteLaserStripesBinary(records, s); });
  // per image: the true camera pose and the stripe's rows; per detection: the true centre and lit point
  sim::CsvWriter images(
      "t_s,index,x_WC_m,y_WC_m,z_WC_m,roll_WC_rad,pitch_WC_rad,yaw_WC_rad,"
      "rows_with_stripe,rows_missed,detections,rays,hits,in_image,occluded");
  sim::CsvWriter pixels("index,u_px,v_px,true_u_px,x_W_m,y_W_m,z_W_m,object_id");
  for (std::size_t k = 0; k < truths.size(); ++k) {
    const auto& t = truths[k];
    const auto& r = records[k];
    images.Time(t.t_ns)
        .Int(static_cast<long long>(t.image_index))
        .Pose(t.X_WC)
        .Int(t.rows_with_stripe)
        .Int(t.rows_missed)
        .Int(static_cast<long long>(r.pixel_count()))
        .Int(t.stats.rays)
        .Int(t.stats.hits)
        .Int(t.stats.in_image)
        .Int(t.stats.occluded)
        .EndRow();
    for (std::size_t i = 0; i < r.pixel_count(); ++i)
      pixels.Int(static_cast<long long>(t.image_index))
          .Num(r.u_px[i])
          .Num(r.v_px[i])
          .Num(t.true_u_px[i])
          .Vec3(t.point_W[i].cast<double>())
          .Int(t.object_id[i])
          .EndRow();
  }
  out.Text("truth/laser_scanner_truth.csv", images.str());
  out.Text("truth/laser_scanner_pixels.csv", pixels.str());
}

}  // namespace

void AddBelief(const SensorModel& model, sim::NominalCalibration* calib) {
  std::visit([&](const auto& m) { Belief(m, calib); }, model);
}

void WriteStreams(const SensorModel& model, const SensorLog& log, const sim::RunDirectory& run,
                  std::vector<std::string>* streams) {
  SEATWIN_DEMAND(log.records.index() == model.index());
  const Out out{run, streams};
  std::visit(
      [&](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        constexpr std::size_t k = kKindIndex<M>;
        Write(m, std::get<k>(log.records), std::get<k>(log.truths), out);
      },
      model);
}

}  // namespace seatwin::sensors
