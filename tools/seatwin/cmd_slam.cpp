// Commands of the slam family (registered from main.cpp):
//   seatwin bench picp [--json] [--quick]: association time against n (thread CPU time, medians) on a flat
//     bumpy relief (grid_time_ratio_10x, the headline) and on a flat seabed (_flat), and registration time and error
//   seatwin bench picp-real RUN_DIR [--json] [--set key=value ...]: pICP on the submap pairs of a finished
//     run (est/registrations.csv), guess and result against the true relative pose (truth/mbes_truth.bin)
// The Open3D side-by-side comparison on the same pairs is the separate bench/picp_open3d target
// (SEATWIN_BUILD_BENCH=ON), so that the seatwin executable never depends on Open3D.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "bench/picp_pairs.h"
#include "scenarios/estimators.h"
#include "scenarios/scenario.h"
#include "sim/dataset.h"
#include "sim/error.h"
#include "slam/association.h"
#include "slam/octree.h"
#include "slam/picp.h"
#include "slam/pose_slam.h"
#include "tools/seatwin/command.h"

namespace seatwin::tools {
namespace {

// the pairs every figure is measured on: bumpy relief, 2 cm point noise, the default P_q0; with
// `translation_prior` the prior has no rotational part, so that every point's gate ellipsoid has the same
// size whatever the patch extent (the rotational part grows the ellipsoids with the lever arm, ∝ √n);
// `flat` gives a flat seabed, where the compatible points per query do not depend on the patch
bench::PicpPairSpec PairSpec(int points, bool translation_prior = false, bool flat = false) {
  bench::PicpPairSpec s;
  if (translation_prior) s.P_q0.bottomRightCorner<3, 3>().setZero();
  s.points = points;
  s.spacing_m = 0.3;
  s.relief_m = flat ? 0.0 : 1.5;
  s.scale_m = 10.0;
  return s;
}

// CPU time of this thread (s): the machine is shared, wall time counts the other processes
double ThreadSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

// build + one association pass over all new points: medians of `reps` (thread CPU time)
struct AssocTiming {
  double build_s = 0.0;
  double query_s = 0.0;
  std::size_t exact_tests = 0;
  std::size_t pairs = 0;
};

AssocTiming TimeAssociation(const bench::PicpPair& pair, slam::AssociationMethod method, int reps) {
  std::vector<Eigen::Vector3d> m;
  std::vector<Eigen::Matrix3d> C;
  slam::MapNewPoints(pair.moved, pair.q0, &m, &C);
  AssocTiming t;
  std::vector<double> build, query;
  for (int r = 0; r < reps; ++r) {
    const double t0 = ThreadSeconds();
    const double cell = method == slam::AssociationMethod::kGrid ? slam::AutoGridCell(pair.ref, C, 7.8147) : 0.0;
    const slam::Associator a(pair.ref, 7.8147, method, cell);
    build.push_back(ThreadSeconds() - t0);
    slam::Associations out;
    const double t1 = ThreadSeconds();
    a.Associate(m, C, &out);
    query.push_back(ThreadSeconds() - t1);
    t.exact_tests = out.exact_tests;
    t.pairs = out.ref.size();
  }
  t.build_s = Median(build);
  t.query_s = Median(query);
  return t;
}

nlohmann::json BenchPicp(bool quick, bool verbose) {
  nlohmann::json out;
  out["benchmark"] = "picp";
  out["timing"] = "thread CPU time, medians";
  // association time against n at a fixed density (the patch grows with n), on a flat seabed, where the
  // work per query (the compatible points) is the same at every n: the O(n) check
  const std::vector<int> sizes = quick ? std::vector<int>{500, 5000} : std::vector<int>{1000, 10000, 30000};
  const int brute_max = quick ? 5000 : 10000;
  const int reps = quick ? 3 : 5;
  nlohmann::json rows = nlohmann::json::array(), relief_rows = nlohmann::json::array();
  std::vector<double> grid_t, kd_t, brute_t, grid_pairs;
  std::vector<double> relief_t, relief_pairs, relief_full_t;
  for (int n : sizes) {
    const bench::PicpPair pair = bench::MakePicpPair(PairSpec(n, true, true), 0);
    const AssocTiming g = TimeAssociation(pair, slam::AssociationMethod::kGrid, reps);
    const AssocTiming k = TimeAssociation(pair, slam::AssociationMethod::kKdTree, reps);
    nlohmann::json row = {{"n_new", pair.moved.size()},
                          {"n_ref", pair.ref.size()},
                          {"grid_build_s", g.build_s},
                          {"grid_query_s", g.query_s},
                          {"grid_s", g.build_s + g.query_s},
                          {"grid_exact_tests", g.exact_tests},
                          {"kdtree_build_s", k.build_s},
                          {"kdtree_query_s", k.query_s},
                          {"kdtree_s", k.build_s + k.query_s},
                          {"kdtree_exact_tests", k.exact_tests},
                          {"compatible_pairs", g.pairs}};
    grid_t.push_back(g.build_s + g.query_s);
    grid_pairs.push_back(static_cast<double>(g.pairs));
    kd_t.push_back(k.build_s + k.query_s);
    if (n <= brute_max) {
      const AssocTiming b = TimeAssociation(pair, slam::AssociationMethod::kBruteForce, 1);
      row["brute_s"] = b.query_s;
      brute_t.push_back(b.query_s);
    }
    // the same sizes on the bumpy relief (with and without the rotational prior): the work per query
    // depends on the local slope, which differs between the small and the large patch
    const bench::PicpPair rp = bench::MakePicpPair(PairSpec(n, true), 0);
    const AssocTiming r = TimeAssociation(rp, slam::AssociationMethod::kGrid, reps);
    const AssocTiming rf = TimeAssociation(bench::MakePicpPair(PairSpec(n), 0), slam::AssociationMethod::kGrid, reps);
    relief_t.push_back(r.build_s + r.query_s);
    relief_pairs.push_back(static_cast<double>(r.pairs));
    relief_full_t.push_back(rf.build_s + rf.query_s);
    relief_rows.push_back({{"n_new", rp.moved.size()},
                           {"n_ref", rp.ref.size()},
                           {"grid_s", r.build_s + r.query_s},
                           {"compatible_pairs", r.pairs},
                           {"grid_full_prior_s", rf.build_s + rf.query_s}});
    if (verbose)
      std::fprintf(stdout, "association n=%zu (flat): grid %.4f s, kd-tree %.4f s%s; relief: grid %.4f s\n",
                   pair.moved.size(), g.build_s + g.query_s, k.build_s + k.query_s,
                   row.contains("brute_s") ? (", brute " + std::to_string(row["brute_s"].get<double>()) + " s").c_str()
                                           : "",
                   r.build_s + r.query_s);
    rows.push_back(row);
  }
  out["association"] = rows;
  out["association_relief"] = relief_rows;
  out["grid_time_ratio_10x_flat"] = grid_t[1] / grid_t[0];
  out["grid_pairs_ratio_10x_flat"] = grid_pairs[1] / grid_pairs[0];
  out["grid_time_per_pair_ratio_10x_flat"] = (grid_t[1] / grid_pairs[1]) / (grid_t[0] / grid_pairs[0]);
  out["kdtree_time_ratio_10x"] = kd_t[1] / kd_t[0];
  if (brute_t.size() >= 2) out["brute_time_ratio_10x"] = brute_t[1] / brute_t[0];
  // on the relief the compatible pairs per query grow with the patch (25.6 at n = 1000, 35 at n = 10000:
  // the small patch has other slopes), so the time per compatible pair tells whether the search is linear
  // (the headline, as the issue defines it: time at 10n over time at n on the bench's relief)
  out["grid_time_ratio_10x"] = relief_t[1] / relief_t[0];
  out["grid_pairs_ratio_10x"] = relief_pairs[1] / relief_pairs[0];
  out["grid_time_per_pair_ratio_10x"] = (relief_t[1] / relief_pairs[1]) / (relief_t[0] / relief_pairs[0]);
  out["grid_time_ratio_10x_full_prior"] = relief_full_t[1] / relief_full_t[0];

  // full registrations on pairs with guesses drawn from P_q0
  const int pairs = quick ? 3 : 10;
  const int points = quick ? 1500 : 4000;
  double et_sum = 0.0, er_sum = 0.0, et_max = 0.0, nees = 0.0, e0_sum = 0.0;
  std::vector<double> times;
  int converged = 0;
  for (int p = 0; p < pairs; ++p) {
    const bench::PicpPair pair = bench::MakePicpPair(PairSpec(points), 100 + p);
    const double t0 = ThreadSeconds();
    const slam::RegistrationResult r = slam::Register(pair.ref, pair.moved, pair.q0);
    times.push_back(ThreadSeconds() - t0);
    const sim::Vector6d e = sim::PoseDifference(r.q, pair.q_true);
    et_sum += e.head<3>().norm();
    et_max = std::max(et_max, e.head<3>().norm());
    er_sum += e.tail<3>().norm() * 180.0 / M_PI;
    e0_sum += sim::PoseDifference(pair.q0.mean, pair.q_true).head<3>().norm();
    nees += e.dot(r.covariance.ldlt().solve(e));
    converged += r.termination == slam::PicpTermination::kConverged ? 1 : 0;
  }
  double time_sum = 0.0;
  for (double t : times) time_sum += t;
  out["registration"] = {{"pairs", pairs},
                         {"points", points},
                         {"mean_time_s", time_sum / pairs},
                         {"median_time_s", Median(times)},
                         {"mean_initial_error_m", e0_sum / pairs},
                         {"mean_translation_error_m", et_sum / pairs},
                         {"max_translation_error_m", et_max},
                         {"mean_rotation_error_deg", er_sum / pairs},
                         {"mean_nees", nees / pairs},
                         {"converged", converged}};
  return out;
}

// ---- seatwin bench picp-real RUN_DIR: pICP on the submap pairs of a finished run ----

// a numeric CSV with a header line, by column name
struct Csv {
  std::map<std::string, std::size_t> col;
  std::vector<std::vector<std::string>> rows;
  double Num(std::size_t r, const std::string& name) const {
    const auto it = col.find(name);
    if (it == col.end()) throw sim::InputError(sim::FileLocation{}, "CSV column '" + name + "' missing");
    return std::stod(rows[r][it->second]);
  }
  const std::string& Str(std::size_t r, const std::string& name) const { return rows[r][col.at(name)]; }
};

Csv ReadCsv(const std::filesystem::path& path) {
  std::istringstream in(sim::ReadFile(path));
  Csv c;
  std::string line;
  const auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::string x;
    std::istringstream ls(l);
    while (std::getline(ls, x, ',')) f.push_back(x);
    return f;
  };
  if (!std::getline(in, line)) throw sim::InputError(sim::FileLocation{path.string()}, "empty CSV");
  const auto head = split(line);
  for (std::size_t k = 0; k < head.size(); ++k) c.col[head[k]] = k;
  while (std::getline(in, line))
    if (!line.empty()) c.rows.push_back(split(line));
  return c;
}

sim::PoseVec PoseColumns(const Csv& c, std::size_t r, const std::string& prefix, const std::string& suffix) {
  static const char* names[] = {"x", "y", "z", "roll", "pitch", "yaw"};
  sim::PoseVec q;
  for (int k = 0; k < 6; ++k)
    q(k) = c.Num(r, prefix + names[k] + (k < 3 ? "_m" : "_rad") + suffix);
  return q;
}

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
  const std::map<std::string, double*> d = {
      {"chi2", &p.chi2},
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

nlohmann::json BenchPicpReal(const std::filesystem::path& run_dir, const std::vector<std::string>& settings,
                             bool from_truth, bool distortion, bool verbose) {
  namespace fs = std::filesystem;
  // the measurements, and the estimator settings of the run (as `seatwin slam` reads them)
  const sim::Dataset data = sim::LoadDataset(run_dir);
  bool pan_tilt = false;
  for (const auto& p : data.pings)
    if (p.sweep_index != data.pings.front().sweep_index) pan_tilt = true;
  scenarios::SlamSection section;
  if (fs::exists(run_dir / "scenario.resolved.yaml"))
    section = scenarios::LoadScenarioFile(run_dir / "scenario.resolved.yaml").slam;
  scenarios::EstimatorConfig config = scenarios::EstimatorConfigFrom(section, pan_tilt);
  for (const auto& s : settings) ApplySetting(s, &config.slam);
  if (const std::string e = config.slam.Validate(); !e.empty()) throw sim::InputError(sim::FileLocation{}, e);
  // dead reckoning and submaps exactly as the run formed them (no SLAM)
  config.run_slam = false;
  const scenarios::EstimatorOutputs est = scenarios::RunEstimators(data, config);
  const auto& submaps = est.submaps;
  std::vector<slam::PointCloud> clouds;
  for (const auto& s : submaps)
    clouds.push_back(config.slam.subsample ? slam::OctreeSubsample(s.points, config.slam.octree) : s.points);
  // the dead-reckoning chain of submap poses (the SLAM state before any update): P_q0 = H P Hᵀ
  slam::PoseSlamConfig chain_cfg = config.slam;
  chain_cfg.overlap_fraction = 1.0;  // an overlap fraction is never > 1: no registration
  slam::PoseSlam chain(chain_cfg);
  for (const auto& s : submaps) chain.AddSubmap(s);
  // truth: the vehicle pose at each central ping (tools may read truth/, slam/ never does)
  const std::vector<sim::MbesPingTruth> ping_truth = sim::PingTruthsFromBinary(
      sim::ReadFile(run_dir / "truth/mbes_truth.bin"), (run_dir / "truth/mbes_truth.bin").string());
  std::map<std::uint64_t, std::size_t> truth_of;
  for (std::size_t k = 0; k < ping_truth.size(); ++k) truth_of[ping_truth[k].ping_index] = k;
  const auto true_X_WI = [&](std::size_t i) {
    const auto& s = submaps.at(i);
    return ping_truth.at(truth_of.at(s.ping_index[s.mp])).X_WB;
  };
  if (distortion) {
    // each submap point against the true beam-axis hit in the true I: the rigid offset of the cloud's frame
    std::map<std::uint64_t, std::size_t> ping_of;
    for (std::size_t k = 0; k < data.pings.size(); ++k) ping_of[data.pings[k].ping_index] = k;
    const double min_range = config.submap.min_range_m;
    double st = 0, sy = 0, sr = 0;
    for (std::size_t i = 0; i < submaps.size(); ++i) {
      const auto& s = submaps[i];
      const Eigen::Isometry3d T_IW = sim::ToIsometry(true_X_WI(i)).inverse();
      std::vector<Eigen::Vector3d> a, b;
      std::size_t j = 0;
      for (std::size_t k = 0; k < s.ping_index.size(); ++k) {
        const sim::MbesPing& ping = data.pings.at(ping_of.at(s.ping_index[k]));
        const sim::MbesPingTruth& tr = ping_truth.at(truth_of.at(s.ping_index[k]));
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
      if (verbose)
        std::printf("submap %3zu: %6zu pts  frame offset t [%+.3f %+.3f %+.3f] m  r [%+.2f %+.2f %+.2f] deg  rms %.3f m\n", i,
                    a.size(), X(0), X(1), X(2), rv.x(), rv.y(), rv.z(), rms);
    }
    if (verbose)
      std::printf("submap frame offsets: mean |t| %.3f m, mean |yaw| %.3f deg, mean rms after fit %.3f m\n",
                  st / submaps.size(), sy / submaps.size(), sr / submaps.size());
  }
  // the pairs and guesses of the run; merged patches placed with the run's final SLAM poses
  const Csv reg = ReadCsv(run_dir / "est/registrations.csv");
  const Csv sm = ReadCsv(run_dir / "est/submaps.csv");
  if (sm.rows.size() != submaps.size())
    throw sim::InputError(sim::FileLocation{(run_dir / "est/submaps.csv").string()},
                          "submap count differs from the re-formed submaps (" + std::to_string(submaps.size()) + ")");
  std::vector<sim::PoseVec> X_WI_final;
  for (std::size_t r = 0; r < sm.rows.size(); ++r) X_WI_final.push_back(PoseColumns(sm, r, "", ""));

  nlohmann::json rows = nlohmann::json::array();
  double sum_t0 = 0, sum_t1 = 0, sum_y0 = 0, sum_y1 = 0, sum_time = 0, sum_nees = 0, sum_nees_floor = 0;
  int n = 0, better_t = 0, better_y = 0, converged = 0, nees_n = 0;
  for (std::size_t r = 0; r < reg.rows.size(); ++r) {
    const auto i = static_cast<std::size_t>(reg.Num(r, "ref_index"));
    const auto nn = static_cast<std::size_t>(reg.Num(r, "new_index"));
    const auto merged = static_cast<std::size_t>(reg.Num(r, "merged"));
    if (reg.Str(r, "outcome") == "too_few_points") continue;
    slam::PointCloud ref = clouds.at(i);
    for (std::size_t k = 1; k < merged; ++k) {
      const sim::PoseVec q = sim::TailToTail(X_WI_final.at(i), X_WI_final.at(i + k));
      const Eigen::Matrix3d R = sim::RotationFromRpy(q(3), q(4), q(5));
      for (std::size_t j = 0; j < clouds.at(i + k).size(); ++j)
        ref.Add(sim::CompoundPoint(q, clouds[i + k].points[j]), R * clouds[i + k].covariances[j] * R.transpose());
    }
    // the guess: the run's mean, the chained DR covariance widened by the gate floor (as PoseSlam does)
    sim::Gaussian6 q0;
    q0.mean = PoseColumns(reg, r, "q0_", "");
    Eigen::MatrixXd H;
    slam::RelativeMeasurement(chain.state(), i, nn, &H);
    q0.cov = H * chain.state_covariance() * H.transpose();
    sim::Vector6d floor;
    floor << Eigen::Vector3d::Constant(config.slam.guess_sigma_floor_m),
        Eigen::Vector3d::Constant(config.slam.guess_sigma_floor_rad);
    q0.cov = 0.5 * (q0.cov + q0.cov.transpose()).eval();
    q0.cov += sim::Matrix6d(floor.cwiseAbs2().asDiagonal()) + sim::Matrix6d::Identity() * 1e-12;
    const sim::PoseVec q_true = sim::TailToTail(true_X_WI(i), true_X_WI(nn));
    // diagnostic: start at the true relative pose (where does the objective's optimum lie?)
    const sim::PoseVec q0_run = q0.mean;
    if (from_truth) q0.mean = q_true;
    const double t0 = ThreadSeconds();
    const slam::RegistrationResult res = slam::Register(ref, clouds.at(nn), q0, config.slam.picp);
    const double secs = ThreadSeconds() - t0;
    const PoseError e0 = ErrorAgainst(q0_run, q_true), e1 = ErrorAgainst(res.q, q_true);
    const sim::PoseVec e = sim::PoseDifference(res.q, q_true);
    const double nees = e.dot(res.covariance.ldlt().solve(e));
    // with the navigation floor of both submaps (the new one's rotated into I_ref)
    sim::Matrix6d Jn;
    sim::Compound(res.q, sim::PoseVec::Zero(), nullptr, &Jn);
    sim::Matrix6d Cf = slam::SubmapNavigationCovariance(submaps[i]) + Jn * slam::SubmapNavigationCovariance(submaps[nn]) * Jn.transpose();
    for (std::size_t k = 1; k < merged; ++k) Cf += slam::SubmapNavigationCovariance(submaps[i + k]) / static_cast<double>(merged);
    const sim::Matrix6d Cn = res.covariance + Cf;
    const double nees_floor = e.dot(Cn.ldlt().solve(e));
    const bool ok = res.termination == slam::PicpTermination::kConverged ||
                    (res.termination == slam::PicpTermination::kDegenerate && res.iterations < config.slam.picp.max_iterations);
    ++n;
    sum_t0 += e0.t.norm();
    sum_t1 += e1.t.norm();
    sum_y0 += std::abs(e0.r.z());
    sum_y1 += std::abs(e1.r.z());
    sum_time += secs;
    better_t += e1.t.norm() < e0.t.norm() ? 1 : 0;
    better_y += std::abs(e1.r.z()) < std::abs(e0.r.z()) ? 1 : 0;
    converged += ok ? 1 : 0;
    if (std::isfinite(nees)) sum_nees += nees, sum_nees_floor += nees_floor, ++nees_n;
    const auto vec = [](const Eigen::Vector3d& v, double s) { return nlohmann::json{v.x() * s, v.y() * s, v.z() * s}; };
    rows.push_back({{"new", nn},
                    {"ref", i},
                    {"merged", merged},
                    {"n_ref", ref.size()},
                    {"n_new", clouds[nn].size()},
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
                    {"time_s", secs}});
    std::string degen;
    for (int k = 0; k < res.degenerate_directions; ++k) {
      // the dominant components of each degenerate direction (scaled coordinates x y z L·roll L·pitch L·yaw)
      static const char* axis[] = {"x", "y", "z", "R", "P", "Y"};
      const sim::Vector6d v = res.hessian_eigenvectors.col(k);
      degen += k ? "," : " [";
      for (int a = 0; a < 6; ++a)
        if (std::abs(v(a)) > 0.4) degen += axis[a];
    }
    if (!degen.empty()) degen += "]";
    if (verbose)
      std::printf("%3zu<-%3zu%s %5zu/%5zu pts  guess |t| %.3f yaw %+.2f  |  picp |t| %.3f yaw %+.2f  %s it %d (%d p2p) "
                  "deg %d%s  NEES %.0f  %.0f ms\n",
                  nn, i, merged > 1 ? "+" : " ", ref.size(), clouds[nn].size(), e0.t.norm(), e0.r.z() * 180 / M_PI,
                  e1.t.norm(), e1.r.z() * 180 / M_PI, slam::ToString(res.termination), res.iterations,
                  res.point_to_point_iterations, res.degenerate_directions, degen.c_str(), nees, secs * 1e3);
  }
  nlohmann::json out;
  out["benchmark"] = "picp-real";
  out["run_dir"] = run_dir.string();
  out["pairs"] = rows;
  const double dn = std::max(n, 1);
  out["summary"] = {{"pairs", n},
                    {"mean_guess_translation_m", sum_t0 / dn},
                    {"mean_picp_translation_m", sum_t1 / dn},
                    {"mean_guess_abs_yaw_deg", sum_y0 / dn * 180 / M_PI},
                    {"mean_picp_abs_yaw_deg", sum_y1 / dn * 180 / M_PI},
                    {"translation_improved", better_t},
                    {"yaw_improved", better_y},
                    {"settled", converged},
                    {"mean_nees", nees_n > 0 ? sum_nees / nees_n : 0.0},
                    {"mean_nees_with_navigation_floor", nees_n > 0 ? sum_nees_floor / nees_n : 0.0},
                    {"mean_time_s", sum_time / dn}};
  return out;
}

}  // namespace

void RegisterSlamCommands(CLI::App& /*app*/, CLI::App& bench, CommandContext& ctx) {
  auto json = std::make_shared<bool>(false);
  auto quick = std::make_shared<bool>(false);
  CLI::App* picp = bench.add_subcommand(
      "picp", "pICP association time against n (support grid, kd-tree, brute force) and registration time/error");
  picp->add_flag("--json", *json, "Print one JSON object to stdout");
  picp->add_flag("--quick", *quick, "Smaller clouds and fewer pairs (a smoke test, not the reported figures)");
  picp->callback([json, quick, &ctx] {
    const nlohmann::json r = BenchPicp(*quick, !*json);
    if (*json) {
      std::printf("%s\n", r.dump().c_str());
    } else {
      const auto& reg = r["registration"];
      std::printf("flat seabed: grid %.2f (pairs ratio %.2f), kdtree %.2f",
                  r["grid_time_ratio_10x_flat"].get<double>(), r["grid_pairs_ratio_10x_flat"].get<double>(),
                  r["kdtree_time_ratio_10x"].get<double>());
      if (r.contains("brute_time_ratio_10x")) std::printf(", brute force %.1f", r["brute_time_ratio_10x"].get<double>());
      std::printf("\ngrid_time_ratio_10x %.2f (goal <= 12; relief, pairs ratio %.2f, per pair %.2f), with the "
                  "rotational prior %.1f",
                  r["grid_time_ratio_10x"].get<double>(), r["grid_pairs_ratio_10x"].get<double>(),
                  r["grid_time_per_pair_ratio_10x"].get<double>(), r["grid_time_ratio_10x_full_prior"].get<double>());
      std::printf("\nregistration: %d pairs of %d points, %.1f ms median (thread CPU), error %.1f mm mean (%.1f mm max), "
                  "%.3f deg, NEES %.1f, %d converged\n",
                  reg["pairs"].get<int>(), reg["points"].get<int>(), 1e3 * reg["median_time_s"].get<double>(),
                  1e3 * reg["mean_translation_error_m"].get<double>(), 1e3 * reg["max_translation_error_m"].get<double>(),
                  reg["mean_rotation_error_deg"].get<double>(), reg["mean_nees"].get<double>(),
                  reg["converged"].get<int>());
    }
    if (r["grid_time_ratio_10x"].get<double>() > 12.0) ctx.exit_code = 1;
  });

  auto run_dir = std::make_shared<std::string>();
  auto settings = std::make_shared<std::vector<std::string>>();
  auto real_json = std::make_shared<bool>(false);
  auto from_truth = std::make_shared<bool>(false);
  auto distortion = std::make_shared<bool>(false);
  CLI::App* real = bench.add_subcommand(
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
      std::printf("%d pairs: translation error guess %.3f m -> pICP %.3f m (%d improved); |yaw| guess %.3f deg -> "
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

}  // namespace seatwin::tools
