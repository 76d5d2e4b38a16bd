// seatwin-bench picp-real RUN_DIR [--json] [--set key=value ...]: pICP on the submap pairs of a finished
// run (est/registrations.csv), guess and result against the true relative pose (truth/mbes_truth.bin).
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/benches.h"
#include "bench/timing.h"
#include "scenarios/estimators.h"
#include "scenarios/run_eval.h"
#include "scenarios/scenario.h"
#include "sim/dataset.h"
#include "sim/error.h"
#include "slam/octree.h"
#include "slam/picp.h"
#include "slam/pose_slam.h"

namespace seatwin::bench {
namespace {

namespace fs = std::filesystem;

// error of an estimate a against the truth t: translation and rotation vector of t⁻¹·a (in I_new)
struct PoseError {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();  // rad
};

PoseError ErrorAgainst(const sim::PoseVec& a, const sim::PoseVec& truth) {
  const Eigen::Isometry3d D = sim::ToIsometry(truth).inverse() * sim::ToIsometry(a);
  const Eigen::AngleAxisd aa(D.linear());
  return {D.translation(), aa.axis() * aa.angle()};
}

// a `key=value` override of the registration settings
void ApplySetting(const std::string& kv, slam::PoseSlamConfig* c) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) throw sim::InputError(sim::FileLocation{}, "--set expects key=value, got '" + kv + "'");
  const std::string k = kv.substr(0, eq);
  const double v = std::stod(kv.substr(eq + 1));
  slam::PicpConfig& p = c->picp;
  const std::map<std::string, double*> d = {{"chi2", &p.chi2},
                                            {"switch_translation_m", &p.switch_translation_m},
                                            {"switch_rotation_rad", &p.switch_rotation_rad},
                                            {"converge_translation_m", &p.converge_translation_m},
                                            {"converge_rotation_rad", &p.converge_rotation_rad},
                                            {"max_plane_flatness", &p.max_plane_flatness},
                                            {"degeneracy_ratio", &p.degeneracy_ratio},
                                            {"grid_cell_m", &p.grid_cell_m},
                                            {"point_to_point_min_sigma_m", &p.point_to_point_min_sigma_m},
                                            {"floor_m", &c->guess_sigma_floor_m},
                                            {"floor_rad", &c->guess_sigma_floor_rad},
                                            {"octree.threshold_m", &c->octree.threshold_m},
                                            {"octree.max_leaf_m", &c->octree.max_leaf_m},
                                            {"octree.min_leaf_m", &c->octree.min_leaf_m}};
  const std::map<std::string, int*> i = {{"max_iterations", &p.max_iterations},
                                         {"plane_points", &p.plane_points},
                                         {"min_plane_points", &p.min_plane_points},
                                         {"min_associations", &p.min_associations}};
  if (auto it = d.find(k); it != d.end()) {
    *it->second = v;
  } else if (auto jt = i.find(k); jt != i.end()) {
    *jt->second = static_cast<int>(v);
  } else if (k == "subsample") {
    c->subsample = v != 0.0;
  } else if (k == "degenerate_at_guess") {
    p.degenerate_at_guess = v != 0.0;
  } else if (k == "centroid_residual") {
    p.centroid_residual = v != 0.0;
  } else if (k == "point_to_point") {
    p.use_point_to_point = v != 0.0;
  } else if (k == "plane_weights") {
    p.plane_weights = v != 0.0 ? slam::PlaneWeights::kNormalVariance : slam::PlaneWeights::kTrace;
  } else {
    throw sim::InputError(sim::FileLocation{}, "--set: unknown key '" + k + "'");
  }
}

// Kabsch: the rigid X with X ⊕ a_k ≈ b_k (least squares), and the rms residual
sim::PoseVec RigidFit(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b, double* rms) {
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < a.size(); ++k) ca += a[k], cb += b[k];
  ca /= static_cast<double>(a.size());
  cb /= static_cast<double>(b.size());
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < a.size(); ++k) S += (b[k] - cb) * (a[k] - ca).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d Dg = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) Dg(2, 2) = -1;
  const Eigen::Matrix3d R = svd.matrixU() * Dg * svd.matrixV().transpose();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = cb - R * ca;
  double ss = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) ss += (T * a[k] - b[k]).squaredNorm();
  *rms = std::sqrt(ss / static_cast<double>(a.size()));
  return sim::FromIsometry(T);
}

// a finished run re-read: its measurements and settings, the submaps as dead reckoning formed them (no
// SLAM), their (optionally subsampled) clouds, the dead-reckoning chain of submap poses and the truth
struct RealRun {
  sim::Dataset data;
  scenarios::EstimatorConfig config;
  scenarios::EstimatorOutputs est;
  std::vector<slam::PointCloud> clouds;
  std::unique_ptr<slam::PoseSlam> chain;  ///< the SLAM state before any update: P_q0 = H P Hᵀ
  std::vector<sim::MbesPingTruth> ping_truth;
  std::map<std::uint64_t, std::size_t> truth_of;  ///< ping index → ping_truth index

  // truth: the vehicle pose at each central ping (tools may read truth/, slam/ never does)
  const sim::PoseVec& TrueXWI(std::size_t i) const {
    const auto& s = est.submaps.at(i);
    return ping_truth.at(truth_of.at(s.ping_index[s.mp])).X_WB;
  }
};

RealRun LoadRealRun(const fs::path& run_dir, const std::vector<std::string>& settings) {
  RealRun run;
  // the measurements, and the estimator settings of the run (as `seatwin slam` reads them)
  run.data = sim::LoadDataset(run_dir);
  bool pan_tilt = false;
  for (const auto& p : run.data.pings)
    if (p.sweep_index != run.data.pings.front().sweep_index) pan_tilt = true;
  scenarios::SlamSection section;
  if (fs::exists(run_dir / "scenario.resolved.yaml"))
    section = scenarios::LoadScenarioFile(run_dir / "scenario.resolved.yaml").slam;
  run.config = scenarios::EstimatorConfigFrom(section, pan_tilt);
  for (const auto& s : settings) ApplySetting(s, &run.config.slam);
  if (const std::string e = run.config.slam.Validate(); !e.empty()) throw sim::InputError(sim::FileLocation{}, e);
  run.config.run_slam = false;
  run.est = scenarios::RunEstimators(run.data, run.config);
  for (const auto& s : run.est.submaps)
    run.clouds.push_back(run.config.slam.subsample ? slam::OctreeSubsample(s.points, run.config.slam.octree)
                                                   : s.points);
  slam::PoseSlamConfig chain_cfg = run.config.slam;
  chain_cfg.overlap_fraction = 1.0;  // an overlap fraction is never > 1: no registration
  run.chain = std::make_unique<slam::PoseSlam>(chain_cfg);
  for (const auto& s : run.est.submaps) run.chain->AddSubmap(s);
  run.ping_truth = sim::PingTruthsFromBinary(sim::ReadFile(run_dir / "truth/mbes_truth.bin"),
                                             (run_dir / "truth/mbes_truth.bin").string());
  for (std::size_t k = 0; k < run.ping_truth.size(); ++k) run.truth_of[run.ping_truth[k].ping_index] = k;
  return run;
}

// diagnostic: each submap point against the true beam-axis hit in the true I: the rigid offset of the
// cloud's frame
void PrintDistortion(const RealRun& run) {
  std::map<std::uint64_t, std::size_t> ping_of;
  for (std::size_t k = 0; k < run.data.pings.size(); ++k) ping_of[run.data.pings[k].ping_index] = k;
  const double min_range = run.config.submap.min_range_m;
  const auto& submaps = run.est.submaps;
  double st = 0, sy = 0, sr = 0;
  for (std::size_t i = 0; i < submaps.size(); ++i) {
    const auto& s = submaps[i];
    const Eigen::Isometry3d T_IW = sim::ToIsometry(run.TrueXWI(i)).inverse();
    std::vector<Eigen::Vector3d> a, b;
    std::size_t j = 0;
    for (std::size_t k = 0; k < s.ping_index.size(); ++k) {
      const sim::MbesPing& ping = run.data.pings.at(ping_of.at(s.ping_index[k]));
      const sim::MbesPingTruth& tr = run.ping_truth.at(run.truth_of.at(s.ping_index[k]));
      for (std::size_t bm = 0; bm < ping.beam_count(); ++bm) {
        if (!ping.valid[bm] || ping.range_m[bm] < min_range) continue;
        if (tr.object_id[bm] >= 0) a.push_back(s.points.points[j]), b.push_back(T_IW * tr.hit_W[bm].cast<double>());
        ++j;
      }
    }
    double rms = 0.0;
    const sim::PoseVec X = RigidFit(a, b, &rms);
    const Eigen::AngleAxisd aa(sim::ToIsometry(X).linear());
    const Eigen::Vector3d rv = aa.axis() * aa.angle() * 180.0 / M_PI;
    st += X.head<3>().norm(), sy += std::abs(rv.z()), sr += rms;
    std::printf("submap %3zu: %6zu pts  frame offset t [%+.3f %+.3f %+.3f] m  r [%+.2f %+.2f %+.2f] deg  rms %.3f m\n",
                i, a.size(), X(0), X(1), X(2), rv.x(), rv.y(), rv.z(), rms);
  }
  std::printf("submap frame offsets: mean |t| %.3f m, mean |yaw| %.3f deg, mean rms after fit %.3f m\n",
              st / submaps.size(), sy / submaps.size(), sr / submaps.size());
}

// the reference patch of a registration: submap i and the next `merged` − 1, placed with the run's final
// SLAM poses
slam::PointCloud MergedReference(const RealRun& run, std::size_t i, std::size_t merged,
                                 const std::vector<sim::PoseVec>& X_WI_final) {
  slam::PointCloud ref = run.clouds.at(i);
  for (std::size_t k = 1; k < merged; ++k) {
    const sim::PoseVec q = sim::TailToTail(X_WI_final.at(i), X_WI_final.at(i + k));
    const Eigen::Matrix3d R = sim::RotationFromRpy(q(3), q(4), q(5));
    for (std::size_t j = 0; j < run.clouds.at(i + k).size(); ++j)
      ref.Add(sim::CompoundPoint(q, run.clouds[i + k].points[j]), R * run.clouds[i + k].covariances[j] * R.transpose());
  }
  return ref;
}

// the guess: the run's mean, the chained DR covariance widened by the gate floor (as PoseSlam does)
sim::Gaussian6 Guess(const RealRun& run, const slam::RegistrationRecord& reg, std::size_t i, std::size_t nn) {
  sim::Gaussian6 q0;
  q0.mean = reg.q0.mean;
  Eigen::MatrixXd H;
  slam::RelativeMeasurement(run.chain->state(), i, nn, &H);
  q0.cov = H * run.chain->state_covariance() * H.transpose();
  sim::Vector6d floor;
  floor << Eigen::Vector3d::Constant(run.config.slam.guess_sigma_floor_m),
      Eigen::Vector3d::Constant(run.config.slam.guess_sigma_floor_rad);
  q0.cov = 0.5 * (q0.cov + q0.cov.transpose()).eval();
  q0.cov += sim::Matrix6d(floor.cwiseAbs2().asDiagonal()) + sim::Matrix6d::Identity() * 1e-12;
  return q0;
}

// the NEES of the result with the navigation floor of both submaps (the new one's rotated into I_ref)
double NeesWithFloor(const RealRun& run, const slam::RegistrationResult& res, const sim::PoseVec& e, std::size_t i,
                     std::size_t nn, std::size_t merged) {
  const auto& submaps = run.est.submaps;
  sim::Matrix6d Jn;
  sim::Compound(res.q, sim::PoseVec::Zero(), nullptr, &Jn);
  sim::Matrix6d Cf = slam::SubmapNavigationCovariance(submaps[i]) +
                     Jn * slam::SubmapNavigationCovariance(submaps[nn]) * Jn.transpose();
  for (std::size_t k = 1; k < merged; ++k)
    Cf += slam::SubmapNavigationCovariance(submaps[i + k]) / static_cast<double>(merged);
  const sim::Matrix6d Cn = res.covariance + Cf;
  return e.dot(Cn.ldlt().solve(e));
}

// the dominant components of each degenerate direction (scaled coordinates x y z L·roll L·pitch L·yaw)
std::string DegenerateAxes(const slam::RegistrationResult& res) {
  static const char* axis[] = {"x", "y", "z", "R", "P", "Y"};
  std::string degen;
  for (int k = 0; k < res.degenerate_directions; ++k) {
    const sim::Vector6d v = res.hessian_eigenvectors.col(k);
    degen += k ? "," : " [";
    for (int a = 0; a < 6; ++a)
      if (std::abs(v(a)) > 0.4) degen += axis[a];
  }
  if (!degen.empty()) degen += "]";
  return degen;
}

// the sums over the registered pairs
struct RealSums {
  double t0 = 0, t1 = 0, y0 = 0, y1 = 0, time = 0, nees = 0, nees_floor = 0;
  int n = 0, better_t = 0, better_y = 0, converged = 0, nees_n = 0;
};

struct PairInputs {
  std::size_t i, nn, merged;
  bool from_truth, verbose;
};

// one registration of the run again: its row, added to the sums
nlohmann::json RegisterPair(const RealRun& run, const slam::PointCloud& ref, sim::Gaussian6 q0, const PairInputs& in,
                            RealSums* sum) {
  const std::size_t i = in.i, nn = in.nn;
  const sim::PoseVec q_true = sim::TailToTail(run.TrueXWI(i), run.TrueXWI(nn));
  // diagnostic: start at the true relative pose (where does the objective's optimum lie?)
  const sim::PoseVec q0_run = q0.mean;
  if (in.from_truth) q0.mean = q_true;
  const double t0 = ThreadCpuSeconds();
  const slam::RegistrationResult res = slam::Register(ref, run.clouds.at(nn), q0, run.config.slam.picp);
  const double secs = ThreadCpuSeconds() - t0;
  const PoseError e0 = ErrorAgainst(q0_run, q_true), e1 = ErrorAgainst(res.q, q_true);
  const sim::PoseVec e = sim::PoseDifference(res.q, q_true);
  const double nees = e.dot(res.covariance.ldlt().solve(e));
  const double nees_floor = NeesWithFloor(run, res, e, i, nn, in.merged);
  const bool ok = res.termination == slam::PicpTermination::kConverged ||
                  (res.termination == slam::PicpTermination::kDegenerate &&
                   res.iterations < run.config.slam.picp.max_iterations);
  ++sum->n;
  sum->t0 += e0.t.norm();
  sum->t1 += e1.t.norm();
  sum->y0 += std::abs(e0.r.z());
  sum->y1 += std::abs(e1.r.z());
  sum->time += secs;
  sum->better_t += e1.t.norm() < e0.t.norm() ? 1 : 0;
  sum->better_y += std::abs(e1.r.z()) < std::abs(e0.r.z()) ? 1 : 0;
  sum->converged += ok ? 1 : 0;
  if (std::isfinite(nees)) sum->nees += nees, sum->nees_floor += nees_floor, ++sum->nees_n;
  if (in.verbose)
    std::printf(
        "%3zu<-%3zu%s %5zu/%5zu pts  guess |t| %.3f yaw %+.2f  |  picp |t| %.3f yaw %+.2f  %s it %d (%d p2p) "
        "deg %d%s  NEES %.0f  %.0f ms\n",
        nn, i, in.merged > 1 ? "+" : " ", ref.size(), run.clouds[nn].size(), e0.t.norm(), e0.r.z() * 180 / M_PI,
        e1.t.norm(), e1.r.z() * 180 / M_PI, slam::ToString(res.termination), res.iterations,
        res.point_to_point_iterations, res.degenerate_directions, DegenerateAxes(res).c_str(), nees, secs * 1e3);
  const auto vec = [](const Eigen::Vector3d& v, double s) { return nlohmann::json{v.x() * s, v.y() * s, v.z() * s}; };
  return {
      {"new", nn},
      {"ref", i},
      {"merged", in.merged},
      {"n_ref", ref.size()},
      {"n_new", run.clouds[nn].size()},
      {"guess_t_m", vec(e0.t, 1.0)},
      {"guess_r_deg", vec(e0.r, 180.0 / M_PI)},
      {"picp_t_m", vec(e1.t, 1.0)},
      {"picp_r_deg", vec(e1.r, 180.0 / M_PI)},
      {"termination", slam::ToString(res.termination)},
      {"iterations", res.iterations},
      {"p2p_iterations", res.point_to_point_iterations},
      {"degenerate_directions", res.degenerate_directions},
      {"hessian_eigenvalues", std::vector<double>(res.hessian_eigenvalues.data(), res.hessian_eigenvalues.data() + 6)},
      {"nees", nees},
      {"nees_with_navigation_floor", nees_floor},
      {"guess_sigma_m", res.guess_sigma_m},
      {"cost", res.cost},
      {"associations_last", res.associations.empty() ? 0 : res.associations.back()},
      {"time_s", secs}};
}

nlohmann::json Summary(const RealSums& s) {
  const double dn = std::max(s.n, 1);
  return {{"pairs", s.n},
          {"mean_guess_translation_m", s.t0 / dn},
          {"mean_picp_translation_m", s.t1 / dn},
          {"mean_guess_abs_yaw_deg", s.y0 / dn * 180 / M_PI},
          {"mean_picp_abs_yaw_deg", s.y1 / dn * 180 / M_PI},
          {"translation_improved", s.better_t},
          {"yaw_improved", s.better_y},
          {"settled", s.converged},
          {"mean_nees", s.nees_n > 0 ? s.nees / s.nees_n : 0.0},
          {"mean_nees_with_navigation_floor", s.nees_n > 0 ? s.nees_floor / s.nees_n : 0.0},
          {"mean_time_s", s.time / dn}};
}

nlohmann::json BenchPicpReal(const fs::path& run_dir, const std::vector<std::string>& settings, bool from_truth,
                             bool distortion, bool verbose) {
  const RealRun run = LoadRealRun(run_dir, settings);
  if (distortion && verbose) PrintDistortion(run);
  // the pairs and guesses of the run; merged patches placed with the run's final SLAM poses
  scenarios::EstimatorOutputs records;
  scenarios::LoadSubmapRecords(run_dir, &records);
  if (records.submap_estimates.size() != run.est.submaps.size())
    throw sim::InputError(sim::FileLocation{(run_dir / "est/submaps.csv").string()},
                          "submap count differs from the re-formed submaps (" + std::to_string(run.est.submaps.size()) +
                              ")");
  std::vector<sim::PoseVec> X_WI_final;
  for (const auto& e : records.submap_estimates) X_WI_final.push_back(e.X_WI_slam);
  nlohmann::json rows = nlohmann::json::array();
  RealSums sums;
  for (const slam::RegistrationRecord& reg : records.registrations) {
    const PairInputs in{reg.ref_indices.front(), reg.new_index, reg.ref_indices.size(), from_truth, verbose};
    if (reg.outcome == slam::RegistrationOutcome::kTooFewPoints) continue;
    const slam::PointCloud ref = MergedReference(run, in.i, in.merged, X_WI_final);
    rows.push_back(RegisterPair(run, ref, Guess(run, reg, in.i, in.nn), in, &sums));
  }
  nlohmann::json out;
  out["benchmark"] = "picp-real";
  out["run_dir"] = run_dir.string();
  out["pairs"] = rows;
  out["summary"] = Summary(sums);
  return out;
}

}  // namespace

void RegisterPicpRealBench(CLI::App& app, BenchContext& ctx) {
  auto run_dir = std::make_shared<std::string>();
  auto settings = std::make_shared<std::vector<std::string>>();
  auto real_json = std::make_shared<bool>(false);
  auto from_truth = std::make_shared<bool>(false);
  auto distortion = std::make_shared<bool>(false);
  CLI::App* real = app.add_subcommand(
      "picp-real", "pICP on the submap pairs of a finished run: guess and result against the true relative pose");
  real->add_option("RUN_DIR", *run_dir, "A run directory written by `seatwin run`")->required();
  real->add_flag("--json", *real_json, "Print one JSON object to stdout");
  real->add_flag("--distortion", *distortion,
                 "Diagnostic: fit each submap's points to the true beam hits in the true I frame (rigid offset, rms)");
  real->add_flag("--from-truth", *from_truth,
                 "Diagnostic: start pICP at the true relative pose (the guess error columns still show the run's q0)");
  real->add_option("--set", *settings,
                   "Override a registration setting, key=value (chi2, plane_points, max_plane_flatness, "
                   "switch_translation_m, converge_translation_m, floor_m, floor_rad, octree.max_leaf_m, ...)");
  real->callback([run_dir, settings, real_json, from_truth, distortion, &ctx] {
    const nlohmann::json r = BenchPicpReal(*run_dir, *settings, *from_truth, *distortion, !*real_json);
    const auto& s = r["summary"];
    if (*real_json) {
      std::printf("%s\n", r.dump().c_str());
    } else {
      std::printf(
          "%d pairs: translation error guess %.3f m -> pICP %.3f m (%d improved); |yaw| guess %.3f deg -> "
          "pICP %.3f deg (%d improved); %d settled; NEES %.1f; %.0f ms/pair\n",
          s["pairs"].get<int>(), s["mean_guess_translation_m"].get<double>(),
          s["mean_picp_translation_m"].get<double>(), s["translation_improved"].get<int>(),
          s["mean_guess_abs_yaw_deg"].get<double>(), s["mean_picp_abs_yaw_deg"].get<double>(),
          s["yaw_improved"].get<int>(), s["settled"].get<int>(), s["mean_nees"].get<double>(),
          1e3 * s["mean_time_s"].get<double>());
    }
    if (s["mean_picp_translation_m"].get<double>() >= s["mean_guess_translation_m"].get<double>()) ctx.exit_code = 1;
  });
}

}  // namespace seatwin::bench
