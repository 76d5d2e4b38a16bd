// The sensor seam (sensors/sensor.h): every member of the closed set samples through the one shape and emits
// the record of its kind; the submit/collect pair gives the one shape's records at any thread count, with a
// watermark that bounds every later record; GPS fixes come at the surface only; the laser's stripe pixels
// are the detector's findings on the formed image, not the true stripe.
#include "sensors/sensor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "sensors/laser/laser_image.h"
#include "sensors/sensor_io.h"
#include "tests/sensors/laser/analytic_scene.h"

namespace seatwin::sensors {
namespace {

constexpr std::uint64_t kSeed = 11;

// a flat seabed at z = 30 m (NED) and a lit, level vehicle 2 m above it moving north at 0.5 m/s
laser::testing::AnalyticScene Seabed() {
  laser::testing::AnalyticScene scene;
  scene.AddPlane(Eigen::Vector3d::UnitZ(), 30.0);
  return scene;
}

sim::TrajectorySample VehicleAt(double t_s, double z_m = 28.0) {
  sim::TrajectorySample x;
  x.t_ns = sim::SecondsToNs(t_s);
  x.X_WB = sim::MakePose(0.5 * t_s, 0.0, z_m, 0.0, 0.0, 0.1);
  x.nu_B << 0.5, 0.0, 0.0, 0.0, 0.0, 0.0;
  return x;
}

// a small, fast multibeam and scanner
mbes::MbesModel SmallMbes() {
  mbes::MbesConfig c;
  c.beam_count = 24;
  c.ping_rate_hz = 4.0;
  mbes::MbesMount mount;
  mount.X_BS_true = mount.X_BS_nominal = sim::MakePose(0.5, 0.0, 0.3, 0.0, 0.0, 0.0);
  return mbes::MbesModel(c, mount);
}

laser::LaserStripeModel SmallScanner(double threshold_dn = 40.0) {
  optics::LaserScannerConfig c = laser::BinnedScannerConfig(8, 256, 250, 5.0);  // 240 × 150 px, 12 steps
  c.triangulation.detection_threshold_dn = threshold_dn;
  laser::LaserStripeMount mount;
  mount.X_BC_true = mount.X_BC_nominal = sim::MakePose(0.5, 0.0, 0.3, 0.0, 0.0, M_PI / 2);  // looking down
  return laser::LaserStripeModel(c, mount, 0.0);
}

// one of each member of the closed set, in SensorModel order
std::vector<std::unique_ptr<SensorModel>> OneOfEach() {
  std::vector<std::unique_ptr<SensorModel>> m;
  m.push_back(std::make_unique<SensorModel>(nav::AhrsModel(nav::AhrsConfig{})));
  m.push_back(std::make_unique<SensorModel>(nav::DepthModel(nav::DepthConfig{})));
  m.push_back(std::make_unique<SensorModel>(nav::DvlModel(nav::DvlConfig{})));
  m.push_back(std::make_unique<SensorModel>(nav::UsblModel(nav::UsblConfig{})));
  m.push_back(std::make_unique<SensorModel>(nav::GpsModel(nav::GpsConfig{})));
  m.push_back(std::make_unique<SensorModel>(SmallMbes()));
  m.push_back(std::make_unique<SensorModel>(SmallScanner()));
  return m;
}

TEST(SensorSeam, EveryMemberSamplesThroughTheOneShapeItsOwnKind) {
  const auto scene = Seabed();
  const auto models = OneOfEach();
  ASSERT_EQ(models.size(), sim::kRecordKinds);
  for (std::size_t k = 0; k < models.size(); ++k) {
    const SensorModel& model = *models[k];
    ASSERT_EQ(model.index(), k);
    const sim::TrajectorySample x = VehicleAt(1.0);
    SensorState state = InitialState(model, kSeed);
    SensorState again = state;
    const SensorSample a = Sample(model, SensorInput{&x, &scene}, Draws{kSeed, 3}, &state);
    const SensorSample b = Sample(model, SensorInput{&x, &scene}, Draws{kSeed, 3}, &again);
    // record and truth of the model's own kind, a pure function of (model, x, scene, seed, index, state)
    EXPECT_EQ(a.record.index(), k) << NameOf(model);
    EXPECT_EQ(a.truth.index(), k) << NameOf(model);
    EXPECT_EQ(a.record, b.record) << NameOf(model);
    EXPECT_EQ(state, again) << NameOf(model);
    // stamped at the step time plus latency (the USBL adds the reply's travel time)
    EXPECT_GE(sim::TimeOf(a.record), x.t_ns + LatencyOf(model)) << NameOf(model);
    // another index draws differently (the GPS's fix is noisy at the surface only, the depth's always)
    if (k != static_cast<std::size_t>(sim::RecordKind::kGps)) {
      SensorState s2 = InitialState(model, kSeed);
      EXPECT_NE(Sample(model, SensorInput{&x, &scene}, Draws{kSeed, 4}, &s2).record, a.record) << NameOf(model);
    }
  }
}

TEST(SensorSeam, SensorsThatNeedASceneTakeNoSamplesInOpenWater) {
  const auto models = OneOfEach();
  for (const auto& m : models) {
    Sensor sensor(*m, kSeed, nullptr, 1);
    EXPECT_EQ(sensor.active(), !NeedsScene(*m)) << NameOf(*m);
    sensor.SubmitDue(VehicleAt(3.0));
    std::vector<SensorSample> out;
    sensor.Collect(/*wait=*/true, &out, nullptr);
    EXPECT_EQ(out.empty(), NeedsScene(*m)) << NameOf(*m);
  }
  EXPECT_TRUE(NeedsScene(SensorModel(SmallScanner())));
  EXPECT_FALSE(NeedsScene(SensorModel(nav::UsblModel(nav::UsblConfig{}))));
}

// the samples of one sensor over 3 s at a 100 Hz step, through the submit/collect pair; checks the watermark
std::vector<SensorSample> Fly(const SensorModel& model, const render::RayScene& scene, int threads) {
  Sensor sensor(model, kSeed, &scene, threads);
  std::vector<SensorSample> out;
  sim::TimeNs bound = sensor.StampBound();
  for (int step = 0; step <= 300; ++step) {
    sensor.SubmitDue(VehicleAt(0.01 * static_cast<double>(step)));
    const std::size_t before = out.size();
    sensor.Collect(/*wait=*/false, &out, nullptr);
    for (std::size_t i = before; i < out.size(); ++i) EXPECT_GE(sim::TimeOf(out[i].record), bound);
    bound = sensor.StampBound();
  }
  const std::size_t before = out.size();
  sensor.Collect(/*wait=*/true, &out, nullptr);
  for (std::size_t i = before; i < out.size(); ++i) EXPECT_GE(sim::TimeOf(out[i].record), bound);
  EXPECT_EQ(sensor.StampBound(), sim::kNeverNs);
  EXPECT_EQ(out.size(), sensor.submitted());
  return out;
}

TEST(SensorSeam, SubmitCollectGivesTheOneShapesRecordsAtAnyThreadCount) {
  const auto scene = Seabed();
  const auto models = OneOfEach();
  for (const auto& m : models) {
    const std::vector<SensorSample> one = Fly(*m, scene, 1);
    const std::vector<SensorSample> three = Fly(*m, scene, 3);
    // the one shape, sample after sample, at the step that took each tick
    const sim::Schedule s = ScheduleOf(*m);
    SensorState state = InitialState(*m, kSeed);
    ASSERT_EQ(one.size(), static_cast<std::size_t>(s.TickCount(sim::SecondsToNs(3.0)))) << NameOf(*m);
    ASSERT_EQ(three.size(), one.size()) << NameOf(*m);
    for (std::size_t i = 0; i < one.size(); ++i) {
      // (the first 10 ms step at or after the tick)
      const sim::TimeNs tick = s.TickTime(static_cast<std::int64_t>(i));
      const sim::TrajectorySample x = VehicleAt(0.01 * static_cast<double>((tick + 9'999'999) / 10'000'000));
      const SensorSample ref = Sample(*m, SensorInput{&x, &scene}, Draws{kSeed, i}, &state);
      EXPECT_EQ(one[i].record, ref.record) << NameOf(*m) << " sample " << i;
      EXPECT_EQ(three[i].record, ref.record) << NameOf(*m) << " sample " << i;
    }
  }
}

TEST(SensorSeam, GpsFixesAtTheSurfaceOnly) {
  nav::GpsConfig c;
  c.dropout_probability = 0.0;
  const SensorModel gps(nav::GpsModel{c});
  SensorState state = InitialState(gps, kSeed);
  const sim::TrajectorySample surface = VehicleAt(2.0, 0.3), dived = VehicleAt(2.0, 5.0);
  const SensorSample up = Sample(gps, SensorInput{&surface, nullptr}, Draws{kSeed, 0}, &state);
  const SensorSample down = Sample(gps, SensorInput{&dived, nullptr}, Draws{kSeed, 0}, &state);
  const auto& fix = std::get<sim::GpsFix>(up.record);
  EXPECT_TRUE(fix.valid);
  EXPECT_LT((fix.p_W_xy - surface.X_WB.head<2>()).norm(), 6.0 * c.horizontal_sigma_m);
  EXPECT_EQ(fix.t_ns, surface.t_ns + sim::SecondsToNs(c.latency_s));
  EXPECT_FALSE(std::get<sim::GpsFix>(down.record).valid);
  EXPECT_TRUE(std::get<nav::GpsTruth>(down.truth).submerged);
}

TEST(SensorSeam, LaserStripesAreTheDetectionsOnTheFormedImage) {
  const auto scene = Seabed();
  const laser::LaserStripeModel scanner = SmallScanner();
  const SensorModel model(scanner);
  SensorState state = InitialState(model, kSeed);
  const sim::TrajectorySample x = VehicleAt(1.0);
  const std::uint64_t image = 14;  // scan 1, step index 2
  const SensorSample s = Sample(model, SensorInput{&x, &scene}, Draws{kSeed, image}, &state);
  const auto& rec = std::get<sim::LaserStripes>(s.record);
  const auto& truth = std::get<laser::LaserStripesTruth>(s.truth);
  EXPECT_EQ(rec.image_index, image);
  EXPECT_EQ(rec.scan_index, 1u);
  EXPECT_EQ(rec.step, scanner.steps()[2]);
  ASSERT_GT(rec.pixel_count(), 50u);
  // the same image formed here, the detector run on each row: exactly the record's pixels
  const Eigen::Isometry3d X_WC = sim::ToIsometry(sim::Compound(x.X_WB, scanner.mount().X_BC_true));
  const laser::StepImage img = laser::RenderStep(scanner.config(), optics::BuildOptics(scanner.config()), scene, X_WC,
                                                 rec.step, kSeed, image);
  std::size_t n = 0;
  for (int row = 0; row < img.image.height; ++row) {
    const laser::RowPeak p = laser::DetectRowPeak(img.image, row, laser::PeakDetector::kGaussian3, 40.0);
    if (!p.valid) continue;
    ASSERT_LT(n, rec.pixel_count());
    EXPECT_EQ(rec.u_px[n], static_cast<float>(p.column_px));
    EXPECT_EQ(rec.v_px[n], static_cast<float>(row));
    EXPECT_EQ(rec.intensity_dn[n], p.peak_dn);
    ++n;
  }
  EXPECT_EQ(n, rec.pixel_count());
  // a noisy measurement near the truth, not the truth: sub-pixel errors on most rows, a rare false peak
  std::vector<double> error;
  int exact = 0, false_peaks = 0;
  for (std::size_t i = 0; i < rec.pixel_count(); ++i) {
    if (truth.object_id[i] < 0) {
      ++false_peaks;
      continue;
    }
    error.push_back(std::abs(rec.u_px[i] - truth.true_u_px[i]));
    exact += error.back() == 0.0;
  }
  std::sort(error.begin(), error.end());
  ASSERT_GT(error.size(), 50u);
  EXPECT_LT(error[error.size() / 2], 0.5);
  EXPECT_LT(error[error.size() * 9 / 10], 1.5);
  EXPECT_GT(error.back(), 0.01);
  EXPECT_LT(exact, static_cast<int>(error.size()) / 10);
  EXPECT_LT(false_peaks, static_cast<int>(rec.pixel_count()) / 20);
  // a detector that sees nothing above full scale reports no pixel, though the true stripe crosses the rows
  const SensorModel blind(SmallScanner(/*threshold_dn=*/1e6));
  SensorState blind_state = InitialState(blind, kSeed);
  const SensorSample none = Sample(blind, SensorInput{&x, &scene}, Draws{kSeed, image}, &blind_state);
  EXPECT_EQ(std::get<sim::LaserStripes>(none.record).pixel_count(), 0u);
  EXPECT_GT(std::get<laser::LaserStripesTruth>(none.truth).rows_with_stripe, 50);
}

TEST(SensorSeam, LogKeepsRecordsAndTruthApartInTheirOwnTypes) {
  const auto scene = Seabed();
  const SensorModel dvl(nav::DvlModel(nav::DvlConfig{}));
  SensorLog log(KindOf(dvl));
  SensorState state = InitialState(dvl, kSeed);
  const sim::TrajectorySample x = VehicleAt(1.0);
  for (std::uint64_t i = 0; i < 3; ++i) log.Append(Sample(dvl, SensorInput{&x, &scene}, Draws{kSeed, i}, &state));
  EXPECT_EQ(log.size(), 3u);
  EXPECT_EQ(std::get<std::vector<sim::DvlSample>>(log.records).size(), 3u);
  EXPECT_EQ(std::get<std::vector<nav::DvlTruth>>(log.truths).size(), 3u);
  EXPECT_EQ(log.RecordAt(1).index(), static_cast<std::size_t>(sim::RecordKind::kDvl));
}

// the DVL belief is the datasheet's output σ at survey speed (the model meets it: Dvl tests), not the per-beam σ
// carried through the Janus geometry a second time
TEST(SensorBelief, DvlVelocitySigmaIsTheDatasheetOutputSigma) {
  nav::DvlConfig c;
  c.velocity_sigma_mps = 0.002;
  c.velocity_sigma_fraction = 0.004;
  c.beam_bias_sigma_mps = 0.0;
  c.beam_angle_deg = 30.0;
  sim::NominalCalibration calib;
  AddBelief(SensorModel(nav::DvlModel(c, "dvl")), &calib);
  EXPECT_NEAR(calib.noise["dvl"]["velocity_mps"], 0.002 + 0.004 * 0.5, 1e-12);
}

}  // namespace
}  // namespace seatwin::sensors
