#include "scenarios/online_estimator.h"

#include <utility>

#include "sim/assert.h"
#include "sim/error.h"
#include "slam/pose_graph.h"

namespace seatwin::scenarios {

namespace {

// dead reckoning from the nominal calibration, starting at the known launch point; the ping poses' attitude
// floored at what the AHRS cannot average (its bias and heading random walk, slam/dr_ekf.h)
slam::DrConfig DrConfigOf(const sim::NominalCalibration& calib) {
  slam::DrConfig c = slam::DrConfigFromCalibration(calib, {}, /*honest_attitude=*/true);
  c.initial_xy_m = calib.initial_position_W_m.head<2>();
  c.initial_sigma_xy_m = calib.initial_position_sigma_m;
  return c;
}

slam::DrConfig ValidDrConfig(const sim::NominalCalibration& calib) {
  const slam::DrConfig c = DrConfigOf(calib);
  if (const std::string problem = c.Validate(); !problem.empty())
    throw sim::InputError(sim::FileLocation{"calib/nominal.json"}, "dead-reckoning configuration: " + problem);
  return c;
}

slam::SubmapConfig ValidSubmapConfig(const EstimatorConfig& config) {
  slam::SubmapConfig c = config.submap;
  c.close_on_sweep = config.pan_tilt;
  if (const std::string problem = c.Validate(); !problem.empty())
    throw sim::InputError(sim::FileLocation{}, "submap configuration: " + problem);
  return c;
}

// the SLAM settings with the heading random walk the vehicle believes (its AHRS datasheet)
slam::PoseSlamConfig SlamConfigOf(const sim::NominalCalibration& calib, const EstimatorConfig& config) {
  slam::PoseSlamConfig c = config.slam;
  if (config.chain_heading)
    if (const auto a = calib.noise.find("ahrs"); a != calib.noise.end())
      if (const auto rw = a->second.find("heading_random_walk_rad_per_sqrt_s"); rw != a->second.end())
        c.heading_random_walk_rad_per_sqrt_s = rw->second;
  // the AHRS roll/pitch bias the DR adds to its ping poses, considered by the SLAM (slam/pose_slam.h)
  c.attitude_bias_sigma_rad = slam::DrConfigFromCalibration(calib, {}, true).attitude_bias_sigma_rad;
  return c;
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

OnlineEstimator::OnlineEstimator(const sim::NominalCalibration& calib, const EstimatorConfig& config,
                                 bool usbl_expected)
    : config_(config),
      slam_config_(SlamConfigOf(calib, config)),
      dr_(ValidDrConfig(calib)),
      builder_(ValidSubmapConfig(config)),
      usbl_expected_(usbl_expected) {
  // the multibeam's position in B: the axis a roll-bias correction turns its beams about (slam/pose_graph.h)
  if (const auto m = calib.X_BS.find("mbes"); m != calib.X_BS.end()) config_.mbes_p_BS_B_m = m->second.head<3>();
  // the USBL-aided filter: the same dead reckoning, also updated with the fixes
  if (usbl_expected) {
    slam::UsblAidedConfig uc = slam::UsblAidedConfigFromCalibration(calib);
    uc.dr = DrConfigOf(calib);
    if (const std::string problem = uc.Validate(); !problem.empty())
      usbl_error_ = std::make_exception_ptr(
          sim::InputError(sim::FileLocation{"calib/nominal.json"}, "USBL-aided configuration: " + problem));
    else
      aided_.emplace(uc);
  }
}

void OnlineEstimator::Add(sim::Record record) {
  const RecordKind kind = sim::KindOf(record);
  if (kind == RecordKind::kUsbl) {
    SEATWIN_DEMAND(usbl_expected_);
    if (usbl_error_) std::rethrow_exception(usbl_error_);
    usbl_seen_ = true;
  }
  merger_.Push(kind, sim::TimeOf(record));
  pending_[static_cast<std::size_t>(kind)].Push(std::move(record));
}

void OnlineEstimator::Add(RecordBatch&& b) {
  for (auto& r : b.records) Add(std::move(r));
  for (std::size_t k = 0; k < kRecordKinds; ++k) merger_.Advance(static_cast<RecordKind>(k), b.t_min_ns[k]);
}

std::size_t OnlineEstimator::ProcessReleased() {
  SEATWIN_DEMAND(!dr_finished_);
  std::size_t n = 0;
  for (RecordKey key; merger_.Pop(&key); ++n) Process(key);
  return n;
}

void OnlineEstimator::Process(const RecordKey& key) {
  // one record in merge order
  const sim::Record r = pending_[static_cast<std::size_t>(key.kind)].Take(key.index);
  std::visit([this](const auto& record) { Update(record); }, r);
}

void OnlineEstimator::Update(const sim::AhrsSample& s) {
  dr_.Update(s);
  if (aided_) aided_->Update(s);
}

void OnlineEstimator::Update(const sim::DepthSample& s) {
  if (dr_.initialized()) dr_.Update(s);
  if (aided_ && aided_->initialized()) aided_->Update(s);
}

void OnlineEstimator::Update(const sim::DvlSample& s) {
  if (dr_.initialized()) dr_.Update(s);
  if (aided_ && aided_->initialized()) aided_->Update(s);
}

void OnlineEstimator::Update(const sim::UsblFix& f) {
  // the aided filter only
  if (aided_ && aided_->initialized()) aided_->Update(f);
}

void OnlineEstimator::Update(const sim::MbesPing& ping) {
  // at each ping, the displacement o_k goes to the submap builder
  if (!dr_.initialized()) return;
  if (aided_ && aided_->initialized()) out_.usbl.push_back(Sample(ping.t_ns, aided_->OnPing(ping).X_WB));
  const slam::PingDisplacement d = dr_.OnPing(ping);
  out_.dr.push_back(Sample(d.t_ns, d.X_WB));
  if (auto s = builder_.Add(ping, d)) AddFormed(std::move(*s));
}

void OnlineEstimator::AddFormed(slam::Submap s) {
  // the DR map: the submap with its dead-reckoning pose
  std::size_t index;
  {
    std::lock_guard<std::mutex> lock(formed_mutex_);
    index = formed_.size();
  }
  AppendMap(s, s.X_WI.mean, static_cast<int>(index), &out_.dr_map);
  std::lock_guard<std::mutex> lock(formed_mutex_);
  formed_.push_back(std::move(s));
}

std::size_t OnlineEstimator::slam_waiting() const {
  std::lock_guard<std::mutex> lock(formed_mutex_);
  return formed_.size() - slam_added_;
}

bool OnlineEstimator::StepSlam() {
  const slam::Submap* next = nullptr;
  {
    std::lock_guard<std::mutex> lock(formed_mutex_);
    if (slam_added_ == formed_.size()) return false;
    next = &formed_[slam_added_++];
  }
  const slam::Submap& s = *next;
  if (!config_.run_slam || slam_error_) return true;
  if (!slam_) {
    // the pose-based EKF SLAM over the submap poses (Ch.2 §4), configured when the first submap needs it
    if (const std::string problem = config_.slam.Validate(); !problem.empty()) {
      slam_error_ = std::make_exception_ptr(
          sim::InputError(sim::FileLocation{}, "pose-based SLAM configuration: " + problem));
      return true;
    }
    slam_.emplace(slam_config_);
  }
  slam_->AddSubmap(s);  // augment, register overlaps, update
  return true;
}

const EstimatorOutputs& OnlineEstimator::FinishDeadReckoning() {
  SEATWIN_DEMAND(merger_.all_closed());
  if (dr_finished_) return out_;
  ProcessReleased();
  SEATWIN_DEMAND(merger_.pending() == 0);
  if (auto s = builder_.Flush()) AddFormed(std::move(*s));
  // no fix at all: no USBL-aided trajectory (as on a dataset without fixes)
  if (!usbl_seen_) out_.usbl.clear();
  dr_finished_ = true;
  return out_;
}

void OnlineEstimator::FinishSlam() {
  SEATWIN_DEMAND(dr_finished_);
  if (slam_finished_) return;
  while (StepSlam()) {
  }
  if (slam_error_) std::rethrow_exception(slam_error_);
  {
    std::lock_guard<std::mutex> lock(formed_mutex_);
    out_.submaps.assign(std::make_move_iterator(formed_.begin()), std::make_move_iterator(formed_.end()));
    formed_.clear();
  }
  // the corrected submap poses with their covariance (the DR ones without SLAM)
  std::vector<sim::Matrix6d> P_slam;
  std::vector<sim::PoseVec> X_map;  // where the clouds go (the corrected poses, or with the roll bias)
  if (slam_) {
    CorrectedSubmaps corrected = CorrectedSubmapsOf(*slam_, out_.submaps, config_);  // EKF or pose graph
    out_.slam_X_WI = std::move(corrected.X_WI);
    P_slam = std::move(corrected.P);
    X_map = std::move(corrected.X_WI_map);
    out_.slam_roll_bias_rad = corrected.roll_bias_rad;
    out_.slam_roll_bias_sigma_rad = corrected.roll_bias_sigma_rad;
    out_.slam_roll_bias_rounds = corrected.roll_bias_rounds;
    out_.registrations = corrected.registrations.empty() ? slam_->registrations() : std::move(corrected.registrations);
    for (const auto& r : out_.registrations) {
      ++out_.registrations_attempted;
      out_.registrations_accepted += r.accepted ? 1 : 0;
    }
  } else {
    for (const auto& s : out_.submaps) {
      out_.slam_X_WI.push_back(s.X_WI.mean);
      P_slam.push_back(s.X_WI.cov);
    }
  }
  for (std::size_t i = 0; i < out_.submaps.size(); ++i) {
    const auto& s = out_.submaps[i];
    out_.submap_estimates.push_back({s.id, s.ping_t_ns[s.mp], s.X_WI.mean, out_.slam_X_WI[i], P_slam[i]});
    out_.submap_pings.push_back({s.ping_index.front(), s.ping_index.back()});
    out_.submap_P_dr.push_back(s.X_WI.cov);
  }
  // per-ping poses rebuilt from the corrected submap poses: X_WB,k = X_WI' ⊕ (⊖X_WI ⊕ X_WB,k), with
  // blend_corrections that of the two submaps whose centres bracket the ping, blended (slam::BlendedCorrectedPose)
  std::size_t ping = 0, points = 0;
  for (const auto& s : out_.submaps) points += s.points.points.size();
  out_.slam_map.p_W.reserve(points), out_.slam_map.submap_id.reserve(points);  // (no regrowth of GB vectors)
  slam::SubmapCorrections corrections;
  for (std::size_t i = 0; i < out_.submaps.size(); ++i) {
    const auto& s = out_.submaps[i];
    corrections.t_centre_ns.push_back(s.ping_t_ns[s.mp]);
    corrections.X_WI_dr.push_back(s.X_WI.mean);
    corrections.X_WI.push_back(out_.slam_X_WI[i]);
  }
  for (std::size_t i = 0; i < out_.submaps.size(); ++i) {
    const auto& s = out_.submaps[i];
    for (std::size_t k = 0; k < s.ping_t_ns.size(); ++k) {
      while (ping < out_.dr.size() && out_.dr[ping].t_ns < s.ping_t_ns[k]) ++ping;
      if (ping >= out_.dr.size()) break;
      const sim::PoseVec X = slam::CorrectedPoseAt(corrections, i, s.ping_t_ns[k], out_.dr[ping].X_WB,
                                                   config_.blend_corrections);
      out_.slam.push_back(Sample(s.ping_t_ns[k], X));
    }
    const sim::PoseVec& X = X_map.size() == out_.submaps.size() ? X_map[i] : out_.slam_X_WI[i];
    if (out_.slam_roll_bias_rad != 0.0) {
      AppendMap(slam::RolledSubmap(s, out_.slam_roll_bias_rad, config_.mbes_p_BS_B_m), X, static_cast<int>(i),
                &out_.slam_map);
    } else {
      AppendMap(s, X, static_cast<int>(i), &out_.slam_map);
    }
  }
  slam_finished_ = true;
}

EstimatorOutputs OnlineEstimator::TakeOutputs() {
  SEATWIN_DEMAND(slam_finished_);
  return std::move(out_);
}

// ---------------------------------------------------------------------------------------------------------

EstimatorWorker::EstimatorWorker(std::unique_ptr<OnlineEstimator> estimator, bool threaded)
    : est_(std::move(estimator)), threaded_(threaded) {
  SEATWIN_DEMAND(est_ != nullptr);
  if (threaded_) {
    dr_thread_ = std::thread([this] { DeadReckoningLoop(); });
    slam_thread_ = std::thread([this] { SlamLoop(); });
  }
}

EstimatorWorker::~EstimatorWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  slam_wake_.notify_all();
  if (dr_thread_.joinable()) dr_thread_.join();
  if (slam_thread_.joinable()) slam_thread_.join();
}

void EstimatorWorker::Feed(RecordBatch&& batch) {
  bool ends = true;
  for (sim::TimeNs t : batch.t_min_ns) ends = ends && t == kNeverNs;
  if (!threaded_) {
    if (error_) return;
    try {
      // inline: the records, then the SLAM of every submap they closed
      est_->Add(std::move(batch));
      est_->ProcessReleased();
      while (est_->StepSlam()) {
      }
    } catch (...) {
      error_ = std::current_exception();
    }
    input_ended_ = input_ended_ || ends;
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    SEATWIN_DEMAND(!input_ended_);
    inbox_.push_back(std::move(batch));
    input_ended_ = ends;
  }
  wake_.notify_one();
}

void EstimatorWorker::EndInput(RecordBatch&& last, DeadReckoningTask after_dead_reckoning) {
  for (sim::TimeNs t : last.t_min_ns) SEATWIN_DEMAND(t == kNeverNs);
  {
    // (set before the input ends: the DR thread takes it once it has)
    std::lock_guard<std::mutex> lock(mutex_);
    after_dr_ = std::move(after_dead_reckoning);
  }
  Feed(std::move(last));
}

void EstimatorWorker::Fail(std::exception_ptr error) {
  if (!error_) error_ = error;
  stop_ = true;
  dr_done_ = slam_done_ = dr_task_done_ = true;
  done_.notify_all();
  wake_.notify_all();
  slam_wake_.notify_all();
}

void EstimatorWorker::DeadReckoningLoop() {
  std::unique_lock<std::mutex> lock(mutex_);
  try {
    while (!stop_) {
      if (!inbox_.empty()) {
        // the records of every batch so far, then the SLAM thread told of the submaps they closed
        std::vector<RecordBatch> batches;
        batches.swap(inbox_);
        lock.unlock();
        for (auto& b : batches) est_->Add(std::move(b));
        est_->ProcessReleased();
        const bool formed = est_->slam_waiting() > 0;
        lock.lock();
        if (formed) ++slam_signal_, slam_wake_.notify_one();
        continue;
      }
      if (input_ended_) {
        // the DR side completed (the SLAM may finish), then the task on it
        const DeadReckoningTask task = std::move(after_dr_);
        lock.unlock();
        const EstimatorOutputs* dr = &est_->FinishDeadReckoning();
        lock.lock();
        dr_outputs_ = dr;
        dr_done_ = true;
        ++slam_signal_;
        done_.notify_all();
        slam_wake_.notify_one();
        if (task) {
          lock.unlock();
          task(*dr);
          lock.lock();
        }
        dr_task_done_ = true;
        done_.notify_all();
        return;
      }
      wake_.wait(lock);
    }
  } catch (...) {
    if (!lock.owns_lock()) lock.lock();
    Fail(std::current_exception());
  }
}

void EstimatorWorker::SlamLoop() {
  std::unique_lock<std::mutex> lock(mutex_);
  try {
    while (!stop_) {
      // (dr_done_ read before the count: once set, every submap is formed; the signal count read with it,
      // so that a submap formed after the count is not waited past)
      const bool dr_done = dr_done_;
      const std::uint64_t signal = slam_signal_;
      lock.unlock();
      const bool stepped = est_->StepSlam();
      lock.lock();
      if (stepped) continue;
      if (dr_done) {
        lock.unlock();
        est_->FinishSlam();
        lock.lock();
        slam_done_ = true;
        done_.notify_all();
        return;
      }
      slam_wake_.wait(lock, [&] { return stop_ || slam_signal_ != signal; });
    }
  } catch (...) {
    if (!lock.owns_lock()) lock.lock();
    Fail(std::current_exception());
  }
}

const EstimatorOutputs& EstimatorWorker::WaitDeadReckoning() {
  if (!threaded_) {
    SEATWIN_DEMAND(input_ended_);
    if (error_) std::rethrow_exception(error_);
    return est_->FinishDeadReckoning();
  }
  std::unique_lock<std::mutex> lock(mutex_);
  SEATWIN_DEMAND(input_ended_);
  done_.wait(lock, [&] { return dr_done_; });
  if (error_) std::rethrow_exception(error_);
  return *dr_outputs_;
}

EstimatorOutputs EstimatorWorker::Finish() {
  if (!threaded_) {
    SEATWIN_DEMAND(input_ended_);
    if (error_) std::rethrow_exception(error_);
    const EstimatorOutputs& dr = est_->FinishDeadReckoning();
    if (after_dr_) std::exchange(after_dr_, nullptr)(dr);
    est_->FinishSlam();
    return est_->TakeOutputs();
  }
  {
    std::unique_lock<std::mutex> lock(mutex_);
    SEATWIN_DEMAND(input_ended_);
    done_.wait(lock, [&] { return slam_done_ && dr_task_done_; });
    if (error_) std::rethrow_exception(error_);
  }
  dr_thread_.join();
  slam_thread_.join();
  return est_->TakeOutputs();
}

}  // namespace seatwin::scenarios
