// The online estimators against the offline ones: the merge watermark (RecordMerger) releases exactly the
// sorted order for any legal arrival order, and an OnlineEstimator fed record by record in an adversarial
// but legal order (streams interleaved at random, pings far behind, watermarks at, below or lagging the
// tightest legal value, processing and SLAM steps at random moments) gives bit for bit what RunEstimators
// gives on the whole dataset; the threaded worker too.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "scenarios/estimators.h"
#include "scenarios/online_estimator.h"
#include "scenarios/record_merge.h"
#include "sim/pose.h"
#include "sim/rng.h"

namespace seatwin::scenarios {
namespace {

constexpr sim::TimeNs kMs = 1'000'000;

// ---- the merger alone ----------------------------------------------------------------------------------

TEST(RecordMerger, EqualTimesReleaseInKindOrderOnlyOnceNoEarlierKindCanCome) {
  RecordMerger m;
  for (std::size_t k = 0; k < kRecordKinds; ++k) m.Advance(static_cast<RecordKind>(k), 0);
  m.Push(RecordKind::kPing, 10 * kMs);
  m.Advance(RecordKind::kPing, 11 * kMs);
  RecordKey key;
  // AHRS, depth, DVL, USBL, GPS could still bring a record at 10 ms, which sorts before the ping (laser
  // stripes at 10 ms would sort after it)
  m.Advance(RecordKind::kAhrs, 10 * kMs);
  m.Advance(RecordKind::kDepth, 11 * kMs);
  m.Advance(RecordKind::kDvl, 11 * kMs);
  m.Advance(RecordKind::kUsbl, 11 * kMs);
  m.Advance(RecordKind::kGps, 11 * kMs);
  m.Advance(RecordKind::kLaserStripes, 10 * kMs);
  EXPECT_FALSE(m.Pop(&key));
  // an AHRS record at the same time comes first
  m.Push(RecordKind::kAhrs, 10 * kMs);
  ASSERT_TRUE(m.Pop(&key));  // (a second AHRS record at 10 ms would have index 1: after it)
  EXPECT_EQ(key, (RecordKey{10 * kMs, RecordKind::kAhrs, 0}));
  EXPECT_FALSE(m.Pop(&key));  // but it would come before the ping
  m.Advance(RecordKind::kAhrs, 10 * kMs + 1);
  ASSERT_TRUE(m.Pop(&key));
  EXPECT_EQ(key, (RecordKey{10 * kMs, RecordKind::kPing, 0}));
  EXPECT_FALSE(m.Pop(&key));
  // a later kind at the same time as a bound of an earlier kind's stream is releasable
  m.Push(RecordKind::kAhrs, 20 * kMs);
  m.Advance(RecordKind::kAhrs, 20 * kMs);  // only a record of index 2 could come at 20 ms: after index 1
  m.Advance(RecordKind::kPing, 20 * kMs);
  m.Advance(RecordKind::kDepth, 20 * kMs);
  m.Advance(RecordKind::kDvl, 20 * kMs);
  m.Advance(RecordKind::kUsbl, 20 * kMs);
  m.Advance(RecordKind::kGps, 20 * kMs);
  m.Advance(RecordKind::kLaserStripes, 20 * kMs);
  ASSERT_TRUE(m.Pop(&key));
  EXPECT_EQ(key, (RecordKey{20 * kMs, RecordKind::kAhrs, 1}));
  // a lower bound than the current one is ignored
  m.Advance(RecordKind::kAhrs, 0);
  m.Push(RecordKind::kDepth, 25 * kMs);
  m.CloseAll();
  ASSERT_TRUE(m.Pop(&key));
  EXPECT_EQ(key, (RecordKey{25 * kMs, RecordKind::kDepth, 0}));
  EXPECT_TRUE(m.all_closed());
  EXPECT_EQ(m.pending(), 0u);
}

TEST(RecordMerger, AnyLegalArrivalOrderReleasesTheSortedOrder) {
  for (std::uint64_t trial = 0; trial < 20; ++trial) {
    sim::Rng rng(trial, sim::StreamId("merger"), 0);
    // streams with coarse times (many ties across and within streams), some not time-monotone
    std::array<std::vector<sim::TimeNs>, kRecordKinds> t;
    std::vector<RecordKey> all;
    for (std::size_t k = 0; k < kRecordKinds; ++k) {
      const std::size_t n = rng.UniformInt(60);
      sim::TimeNs now = 0;
      for (std::size_t i = 0; i < n; ++i) {
        now += static_cast<sim::TimeNs>(rng.UniformInt(3));
        const sim::TimeNs jitter = k == 3 ? static_cast<sim::TimeNs>(rng.UniformInt(4)) : 0;  // USBL: non-monotone
        t[k].push_back(now + jitter);
        all.push_back({now + jitter, static_cast<RecordKind>(k), i});
      }
    }
    std::sort(all.begin(), all.end());
    // each stream's tightest legal watermark after i records: min of its remaining times
    std::array<std::vector<sim::TimeNs>, kRecordKinds> suffix;
    for (std::size_t k = 0; k < kRecordKinds; ++k) {
      suffix[k].assign(t[k].size() + 1, kNeverNs);
      for (std::size_t i = t[k].size(); i-- > 0;) suffix[k][i] = std::min(suffix[k][i + 1], t[k][i]);
    }
    RecordMerger m;
    std::array<std::size_t, kRecordKinds> next{};
    std::vector<RecordKey> released;
    RecordKey key;
    for (;;) {
      std::vector<std::size_t> open;
      for (std::size_t k = 0; k < kRecordKinds; ++k)
        if (next[k] < t[k].size()) open.push_back(k);
      if (open.empty()) break;
      const std::size_t k = open[rng.UniformInt(open.size())];
      for (std::uint64_t burst = 1 + rng.UniformInt(5); burst > 0 && next[k] < t[k].size(); --burst)
        m.Push(static_cast<RecordKind>(k), t[k][next[k]++]);
      // a legal watermark: the tightest, a lower one, or none
      const double u = rng.Uniform();
      if (u < 0.5)
        m.Advance(static_cast<RecordKind>(k), suffix[k][next[k]]);
      else if (u < 0.8 && suffix[k][next[k]] != kNeverNs)
        m.Advance(static_cast<RecordKind>(k), suffix[k][next[k]] - static_cast<sim::TimeNs>(rng.UniformInt(3)));
      while (m.Pop(&key)) released.push_back(key);
      // nothing released may sort after a record still to come
      for (std::size_t j = 0; j < kRecordKinds; ++j) {
        if (next[j] < t[j].size() && !released.empty()) {
          ASSERT_LT(released.back(), (RecordKey{suffix[j][next[j]], static_cast<RecordKind>(j), next[j]}));
        }
      }
    }
    m.CloseAll();
    while (m.Pop(&key)) released.push_back(key);
    EXPECT_EQ(released, all) << "trial " << trial;
  }
}

// ---- a synthetic survey ---------------------------------------------------------------------------------

// a bumpy seabed (NED: depth of the bottom at x, y)
double SeabedDepth(double x, double y) { return 30.0 + 1.5 * std::sin(x / 7.0) * std::cos(y / 5.0) + 0.02 * x; }

// a lawnmower at 1 m/s and 20 m depth: 4 legs of 45 m along ±x, 10 m apart, with noisy navigation records
// and pings of 32 beams, at rates whose ticks coincide (equal time stamps across streams) and a USBL whose
// stamps carry the travel time (not monotone)
sim::Dataset Survey() {
  sim::Dataset d;
  const std::uint64_t seed = 7;
  const double leg_m = 45.0, spacing_m = 10.0, speed = 1.0;
  const double leg_s = leg_m / speed, turn_s = spacing_m / speed;
  const double total_s = 4 * leg_s + 3 * turn_s;
  // pose at time t along the path (straight turns: the vehicle goes sideways between legs)
  const auto pose = [&](double t) {
    const int leg = std::min(3, static_cast<int>(t / (leg_s + turn_s)));
    const double tl = t - leg * (leg_s + turn_s);
    const bool forward = leg % 2 == 0;
    double x, y = leg * spacing_m;
    if (tl <= leg_s) {
      x = forward ? tl * speed : leg_m - tl * speed;
    } else {
      x = forward ? leg_m : 0.0;
      y += (tl - leg_s) * speed;
    }
    return sim::MakePose(x, y, 20.0, 0.0, 0.0, forward ? 0.0 : std::numbers::pi);
  };
  const auto ns = [](double t_s) { return static_cast<sim::TimeNs>(std::llround(t_s * 1e9)); };
  d.calib.X_BS["dvl"] = sim::PoseVec::Zero();
  d.calib.X_BS["ahrs"] = sim::PoseVec::Zero();
  d.calib.X_BS["depth"] = sim::PoseVec::Zero();
  d.calib.X_BS["mbes"] = sim::PoseVec::Zero();
  d.calib.noise["dvl"]["velocity_mps"] = 0.01;
  d.calib.noise["ahrs"]["roll_rad"] = 0.002;
  d.calib.noise["ahrs"]["pitch_rad"] = 0.002;
  d.calib.noise["ahrs"]["yaw_rad"] = 0.01;
  d.calib.noise["ahrs"]["rate_radps"] = 0.001;
  d.calib.noise["ahrs"]["heading_random_walk_rad_per_sqrt_s"] = 1e-4;
  d.calib.noise["depth"]["depth_m"] = 0.02;
  d.calib.noise["usbl"]["range_sigma_m"] = 0.1;
  d.calib.noise["usbl"]["bearing_rad"] = 0.01;
  d.calib.noise["usbl"]["elevation_rad"] = 0.01;
  d.calib.initial_position_W_m = pose(0).head<3>();
  d.calib.initial_position_sigma_m = 0.5;
  // AHRS 20 Hz, depth 10 Hz, DVL 5 Hz, USBL 1 Hz, pings 4 Hz
  for (std::uint64_t k = 0; 0.05 * static_cast<double>(k) <= total_s; ++k) {
    const double t = 0.05 * static_cast<double>(k);
    sim::Rng r(seed, sim::StreamId("ahrs"), k);
    sim::AhrsSample a;
    a.t_ns = ns(t);
    const sim::PoseVec X = pose(t);
    a.rpy_rad = X.tail<3>() + Eigen::Vector3d(r.Normal(0, 0.002), r.Normal(0, 0.002), r.Normal(0, 0.01));
    d.ahrs.push_back(a);
  }
  for (std::uint64_t k = 0; 0.1 * static_cast<double>(k) <= total_s; ++k) {
    const double t = 0.1 * static_cast<double>(k);
    sim::Rng r(seed, sim::StreamId("depth"), k);
    sim::DepthSample s;
    s.t_ns = ns(t);
    s.depth_m = pose(t)[2] + r.Normal(0, 0.02);
    s.pressure_pa = 101325.0 + 1025.0 * 9.81 * s.depth_m;
    d.depth.push_back(s);
  }
  for (std::uint64_t k = 0; 0.2 * static_cast<double>(k) <= total_s; ++k) {
    const double t = 0.2 * static_cast<double>(k);
    sim::Rng r(seed, sim::StreamId("dvl"), k);
    const sim::PoseVec X0 = pose(t), X1 = pose(t + 0.01);
    // body velocity from the path's finite difference
    const Eigen::Vector3d v_W = (X1.head<3>() - X0.head<3>()) / 0.01;
    sim::DvlSample s;
    s.t_ns = ns(t);
    s.valid = true;
    s.v_S = sim::RotationFromRpy(X0[3], X0[4], X0[5]).transpose() * v_W +
            Eigen::Vector3d(r.Normal(0, 0.01), r.Normal(0, 0.01), r.Normal(0, 0.01));
    s.altitude_m = SeabedDepth(X0[0], X0[1]) - X0[2];
    s.beam_valid = {1, 1, 1, 1};
    d.dvl.push_back(s);
  }
  for (std::uint64_t k = 0; static_cast<double>(k) <= total_s; ++k) {
    const double t = static_cast<double>(k);
    sim::Rng r(seed, sim::StreamId("usbl"), k);
    sim::UsblFix f;
    f.t_ns = ns(t) + static_cast<sim::TimeNs>(r.UniformInt(1500)) * kMs;  // travel time + latency: may pass the next
    f.valid = r.Uniform() < 0.9;
    f.p_W = pose(t).head<3>() + Eigen::Vector3d(r.Normal(0, 0.5), r.Normal(0, 0.5), r.Normal(0, 0.2));
    f.slant_range_m = f.p_W.norm();
    d.usbl.push_back(f);
  }
  for (std::uint64_t k = 0; 0.25 * static_cast<double>(k) <= total_s; ++k) {
    const double t = 0.25 * static_cast<double>(k);
    sim::Rng r(seed, sim::StreamId("mbes"), k);
    const sim::PoseVec X = pose(t);
    const Eigen::Matrix3d R_WB = sim::RotationFromRpy(X[3], X[4], X[5]);
    sim::MbesPing p;
    p.t_ns = ns(t);
    p.ping_index = k;
    for (int i = 0; i < 32; ++i) {
      const double b = (-60.0 + 120.0 * i / 31.0) * std::numbers::pi / 180.0;
      const Eigen::Vector3d u_W = R_WB * Eigen::Vector3d(0, std::sin(b), std::cos(b));
      // the range to the seabed along the beam (fixed point on the bumpy depth)
      double range = (SeabedDepth(X[0], X[1]) - X[2]) / u_W.z();
      for (int it = 0; it < 6; ++it) {
        const Eigen::Vector3d q = X.head<3>() + range * u_W;
        range = (SeabedDepth(q.x(), q.y()) - X[2]) / u_W.z();
      }
      p.beam_angle_rad.push_back(static_cast<float>(b));
      p.range_m.push_back(static_cast<float>(range + r.Normal(0, 0.03)));
      p.valid.push_back(1);
      p.intensity_db.push_back(-20.0f);
      p.sigma_range_m.push_back(0.03f);
      p.sigma_angle_rad.push_back(0.002f);
    }
    d.pings.push_back(std::move(p));
  }
  return d;
}

EstimatorConfig SurveyConfig() {
  EstimatorConfig c;
  c.slam = slam::PoseSlamConfig::Recommended25D();
  c.submap.min_size_m = 15.0;
  c.submap.max_size_m = 25.0;
  return c;
}

// bit-for-bit equality of everything the estimators output
void ExpectIdentical(const EstimatorOutputs& a, const EstimatorOutputs& b) {
  EXPECT_EQ(a.dr, b.dr);
  EXPECT_EQ(a.usbl, b.usbl);
  EXPECT_EQ(a.slam, b.slam);
  ASSERT_EQ(a.submaps.size(), b.submaps.size());
  for (std::size_t i = 0; i < a.submaps.size(); ++i) {
    EXPECT_EQ(a.submaps[i].id, b.submaps[i].id);
    EXPECT_EQ(a.submaps[i].X_WI.mean, b.submaps[i].X_WI.mean);
    EXPECT_EQ(a.submaps[i].X_WI.cov, b.submaps[i].X_WI.cov);
    EXPECT_EQ(a.submaps[i].ping_index, b.submaps[i].ping_index);
    EXPECT_EQ(a.submaps[i].points.points, b.submaps[i].points.points);
  }
  EXPECT_EQ(a.slam_X_WI, b.slam_X_WI);
  ASSERT_EQ(a.submap_estimates.size(), b.submap_estimates.size());
  for (std::size_t i = 0; i < a.submap_estimates.size(); ++i) {
    EXPECT_EQ(a.submap_estimates[i].t_center_ns, b.submap_estimates[i].t_center_ns);
    EXPECT_EQ(a.submap_estimates[i].X_WI_slam, b.submap_estimates[i].X_WI_slam);
    EXPECT_EQ(a.submap_estimates[i].P_slam, b.submap_estimates[i].P_slam);
  }
  ASSERT_EQ(a.registrations.size(), b.registrations.size());
  for (std::size_t i = 0; i < a.registrations.size(); ++i) {
    const auto &ra = a.registrations[i], &rb = b.registrations[i];
    EXPECT_EQ(ra.new_index, rb.new_index);
    EXPECT_EQ(ra.ref_indices, rb.ref_indices);
    EXPECT_EQ(ra.q0.mean, rb.q0.mean);
    EXPECT_EQ(ra.result.q, rb.result.q);
    EXPECT_EQ(ra.result.covariance, rb.result.covariance);
    EXPECT_EQ(ra.outcome, rb.outcome);
    EXPECT_EQ(ra.accepted, rb.accepted);
    EXPECT_EQ(ra.nis, rb.nis);
  }
  EXPECT_EQ(a.dr_map.p_W, b.dr_map.p_W);
  EXPECT_EQ(a.dr_map.submap_id, b.dr_map.submap_id);
  EXPECT_EQ(a.slam_map.p_W, b.slam_map.p_W);
  EXPECT_EQ(a.slam_map.submap_id, b.slam_map.submap_id);
  EXPECT_EQ(a.registrations_attempted, b.registrations_attempted);
  EXPECT_EQ(a.registrations_accepted, b.registrations_accepted);
}

// the dataset's streams by record kind (sim::RecordKind): their records and suffix minima
struct KindStreams {
  std::array<std::vector<sim::Record>, kRecordKinds> records;
  std::array<std::vector<sim::TimeNs>, kRecordKinds> suffix;
  explicit KindStreams(const sim::Dataset& d) {
    Put(RecordKind::kAhrs, d.ahrs);
    Put(RecordKind::kDepth, d.depth);
    Put(RecordKind::kDvl, d.dvl);
    Put(RecordKind::kUsbl, d.usbl);
    Put(RecordKind::kPing, d.pings);
    for (std::size_t k = 0; k < kRecordKinds; ++k) {
      suffix[k].assign(records[k].size() + 1, kNeverNs);
      for (std::size_t i = records[k].size(); i-- > 0;)
        suffix[k][i] = std::min(suffix[k][i + 1], sim::TimeOf(records[k][i]));
    }
  }
  template <class T>
  void Put(RecordKind kind, const std::vector<T>& from) {
    records[static_cast<std::size_t>(kind)].assign(from.begin(), from.end());
  }
};

class OnlineEstimatorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data_ = new sim::Dataset(Survey());
    offline_ = new EstimatorOutputs(RunEstimators(*data_, SurveyConfig()));
  }
  static void TearDownTestSuite() {
    delete data_;
    delete offline_;
  }
  static sim::Dataset* data_;
  static EstimatorOutputs* offline_;
};
sim::Dataset* OnlineEstimatorTest::data_ = nullptr;
EstimatorOutputs* OnlineEstimatorTest::offline_ = nullptr;

TEST_F(OnlineEstimatorTest, TheSurveyExercisesEveryStage) {
  // (a comparison of empty outputs could not fail)
  EXPECT_GT(offline_->dr.size(), 800u);
  EXPECT_FALSE(offline_->usbl.empty());
  EXPECT_GE(offline_->submaps.size(), 6u);
  EXPECT_GT(offline_->registrations_attempted, 0);
  EXPECT_EQ(offline_->slam.size(), offline_->dr.size());
  // the USBL stamps are not monotone, so the watermark is not just the last time stamp
  bool monotone = true;
  for (std::size_t i = 1; i < data_->usbl.size(); ++i)
    monotone = monotone && data_->usbl[i].t_ns >= data_->usbl[i - 1].t_ns;
  EXPECT_FALSE(monotone);
}

TEST_F(OnlineEstimatorTest, AdversarialLegalFeedGivesTheOfflineOutputsBitForBit) {
  const sim::Dataset& d = *data_;
  for (std::uint64_t trial = 0; trial < 2; ++trial) {
    sim::Rng rng(trial, sim::StreamId("feed"), 0);
    OnlineEstimator est(d.calib, SurveyConfig(), /*usbl_expected=*/true);
    const KindStreams streams(d);
    const auto& suffix = streams.suffix;
    // every stream's first watermark (the streams this dataset lacks, GPS and laser, close at once)
    for (std::size_t k = 0; k < kRecordKinds; ++k) est.Advance(static_cast<RecordKind>(k), suffix[k][0]);
    std::array<std::size_t, kRecordKinds> next{};
    int slam_steps = 0;
    for (;;) {
      std::vector<std::size_t> open;
      for (std::size_t k = 0; k < kRecordKinds; ++k)
        if (next[k] < streams.records[k].size()) open.push_back(k);
      if (open.empty()) break;
      // pings come in rarer, larger bursts (traced on pool threads, far behind the navigation)
      const std::size_t k = open[rng.UniformInt(open.size())];
      const bool ping = static_cast<RecordKind>(k) == RecordKind::kPing;
      const std::uint64_t burst = ping ? 1 + rng.UniformInt(40) : 1 + rng.UniformInt(25);
      for (std::uint64_t b = 0; b < burst && next[k] < streams.records[k].size(); ++b)
        est.Add(streams.records[k][next[k]++]);
      // a legal watermark: the tightest (equal to the next record's stamp), a lagging one, or none
      const double u = rng.Uniform();
      const sim::TimeNs tight = suffix[k][next[k]];
      if (u < 0.5)
        est.Advance(static_cast<RecordKind>(k), tight);
      else if (u < 0.8 && tight != kNeverNs)
        est.Advance(static_cast<RecordKind>(k), tight - static_cast<sim::TimeNs>(rng.UniformInt(500)) * kMs);
      // processing and SLAM at random moments
      if (rng.Uniform() < 0.6) est.ProcessReleased();
      if (rng.Uniform() < 0.3 && est.StepSlam()) ++slam_steps;
    }
    est.CloseAll();
    if (rng.Uniform() < 0.5) est.ProcessReleased();
    est.FinishDeadReckoning();
    est.FinishSlam();
    const EstimatorOutputs online = est.TakeOutputs();
    EXPECT_GT(slam_steps, 0);
    ExpectIdentical(online, *offline_);
  }
}

TEST_F(OnlineEstimatorTest, DeadReckoningSideIsFinalBeforeTheSlamTail) {
  const sim::Dataset& d = *data_;
  OnlineEstimator est(d.calib, SurveyConfig(), true);
  for (const auto& s : d.ahrs) est.Add(s);
  for (const auto& s : d.depth) est.Add(s);
  for (const auto& s : d.dvl) est.Add(s);
  for (const auto& f : d.usbl) est.Add(f);
  for (const auto& p : d.pings) est.Add(p);
  est.CloseAll();
  const EstimatorOutputs& dr = est.FinishDeadReckoning();
  // every submap formed, none in the SLAM yet
  EXPECT_EQ(est.slam_waiting(), offline_->submaps.size());
  EXPECT_EQ(dr.dr, offline_->dr);
  EXPECT_EQ(dr.usbl, offline_->usbl);
  EXPECT_EQ(dr.dr_map.p_W, offline_->dr_map.p_W);
  EXPECT_TRUE(dr.slam.empty());
  const std::vector<sim::TrajectorySample> dr_before = dr.dr;
  est.FinishSlam();
  EXPECT_EQ(dr.dr, dr_before);  // the SLAM tail wrote no DR field
  ExpectIdentical(est.TakeOutputs(), *offline_);
}

TEST_F(OnlineEstimatorTest, WorkerThreadedAndInlineGiveTheOfflineOutputs) {
  const sim::Dataset& d = *data_;
  for (bool threaded : {false, true}) {
    EstimatorWorker worker(std::make_unique<OnlineEstimator>(d.calib, SurveyConfig(), true), threaded);
    // batches of 2 s of records, each stream's watermark the next record's stamp (pings 3 s behind)
    std::array<std::size_t, kRecordKinds> next{};
    const KindStreams streams(d);
    for (sim::TimeNs until = 0;; until += 2000 * kMs) {
      RecordBatch b;
      for (std::size_t k = 0; k < kRecordKinds; ++k) {
        const auto& from = streams.records[k];
        const sim::TimeNs t_max = static_cast<RecordKind>(k) == RecordKind::kPing ? until - 3000 * kMs : until;
        while (next[k] < from.size() && sim::TimeOf(from[next[k]]) <= t_max) b.records.push_back(from[next[k]++]);
        b.t_min_ns[k] = streams.suffix[k][next[k]];
      }
      bool ends = true;
      for (sim::TimeNs t : b.t_min_ns) ends = ends && t == kNeverNs;
      worker.Feed(std::move(b));
      if (ends) break;
    }
    const EstimatorOutputs& dr = worker.WaitDeadReckoning();
    EXPECT_EQ(dr.dr, offline_->dr) << "threaded " << threaded;
    ExpectIdentical(worker.Finish(), *offline_);
  }
}

TEST_F(OnlineEstimatorTest, WorkerRunsTheDeadReckoningTaskOnTheFinalDrSideBeforeFinishReturns) {
  const sim::Dataset& d = *data_;
  for (bool threaded : {false, true}) {
    EstimatorWorker worker(std::make_unique<OnlineEstimator>(d.calib, SurveyConfig(), true), threaded);
    // the first half of every stream, then the rest with the end of the input
    const KindStreams streams(d);
    RecordBatch first, last;
    for (std::size_t k = 0; k < kRecordKinds; ++k) {
      const auto& from = streams.records[k];
      const std::size_t half = from.size() / 2;
      first.records.insert(first.records.end(), from.begin(), from.begin() + static_cast<std::ptrdiff_t>(half));
      last.records.insert(last.records.end(), from.begin() + static_cast<std::ptrdiff_t>(half), from.end());
      first.t_min_ns[k] = streams.suffix[k][half];
      last.t_min_ns[k] = kNeverNs;
    }
    worker.Feed(std::move(first));
    std::vector<sim::TrajectorySample> seen_dr;  // (the task reads only the DR fields: the SLAM side may still run)
    std::size_t seen_map = 0;
    worker.EndInput(std::move(last), [&](const EstimatorOutputs& dr) {
      seen_dr = dr.dr;
      seen_map = dr.dr_map.p_W.size();
    });
    const EstimatorOutputs out = worker.Finish();
    EXPECT_EQ(seen_dr, offline_->dr) << "threaded " << threaded;
    EXPECT_EQ(seen_map, offline_->dr_map.p_W.size());
    ExpectIdentical(out, *offline_);
  }
}

TEST(OnlineEstimator, UsblExpectedButNoFixGivesNoAidedTrajectory) {
  sim::Dataset d = Survey();
  d.usbl.clear();
  const EstimatorOutputs offline = RunEstimators(d, SurveyConfig());
  EXPECT_TRUE(offline.usbl.empty());
  // online, the USBL configured but silent: the aided filter ran, its trajectory is dropped
  OnlineEstimator est(d.calib, SurveyConfig(), /*usbl_expected=*/true);
  for (const auto& s : d.ahrs) est.Add(s);
  for (const auto& s : d.depth) est.Add(s);
  for (const auto& s : d.dvl) est.Add(s);
  for (const auto& p : d.pings) est.Add(p);
  est.CloseAll();
  est.FinishDeadReckoning();
  est.FinishSlam();
  ExpectIdentical(est.TakeOutputs(), offline);
}

}  // namespace
}  // namespace seatwin::scenarios
