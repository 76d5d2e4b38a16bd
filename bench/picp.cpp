// seatwin-bench picp [--json] [--quick]: association time against n (thread CPU time, medians) on a flat
// bumpy relief (grid_time_ratio_10x, the headline) and on a flat seabed (_flat), and registration time and
// error. The Open3D side-by-side comparison on the same pairs is the separate bench/picp_open3d target
// (SEATWIN_BUILD_BENCH=ON), so that no seatwin executable depends on Open3D.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/benches.h"
#include "bench/picp_pairs.h"
#include "bench/timing.h"
#include "slam/association.h"
#include "slam/picp.h"

namespace seatwin::bench {
namespace {

// the pairs every figure is measured on: bumpy relief, 2 cm point noise, the default P_q0; with
// `translation_prior` the prior has no rotational part, so that every point's gate ellipsoid has the same
// size whatever the patch extent (the rotational part grows the ellipsoids with the lever arm, ∝ √n);
// `flat` gives a flat seabed, where the compatible points per query do not depend on the patch
PicpPairSpec PairSpec(int points, bool translation_prior = false, bool flat = false) {
  PicpPairSpec s;
  if (translation_prior) s.P_q0.bottomRightCorner<3, 3>().setZero();
  s.points = points;
  s.spacing_m = 0.3;
  s.relief_m = flat ? 0.0 : 1.5;
  s.scale_m = 10.0;
  return s;
}

// build + one association pass over all new points: medians of `reps` (thread CPU time)
struct AssocTiming {
  double build_s = 0.0;
  double query_s = 0.0;
  std::size_t exact_tests = 0;
  std::size_t pairs = 0;
};

AssocTiming TimeAssociation(const PicpPair& pair, slam::AssociationMethod method, int reps) {
  std::vector<Eigen::Vector3d> m;
  std::vector<Eigen::Matrix3d> C;
  slam::MapNewPoints(pair.moved, pair.q0, &m, &C);
  AssocTiming t;
  std::vector<double> build, query;
  for (int r = 0; r < reps; ++r) {
    const double t0 = ThreadCpuSeconds();
    const double cell = method == slam::AssociationMethod::kGrid ? slam::AutoGridCell(pair.ref, C, 7.8147) : 0.0;
    const slam::Associator a(pair.ref, 7.8147, method, cell);
    build.push_back(ThreadCpuSeconds() - t0);
    slam::Associations out;
    const double t1 = ThreadCpuSeconds();
    a.Associate(m, C, &out);
    query.push_back(ThreadCpuSeconds() - t1);
    t.exact_tests = out.exact_tests;
    t.pairs = out.ref.size();
  }
  t.build_s = Median(build);
  t.query_s = Median(query);
  return t;
}

// the association times of one n, on the flat seabed and on the relief
struct AssocSeries {
  std::vector<double> grid_t, kd_t, brute_t, grid_pairs, relief_t, relief_pairs, relief_full_t;
  nlohmann::json rows = nlohmann::json::array(), relief_rows = nlohmann::json::array();
};

void AssociationAt(int n, int reps, int brute_max, bool verbose, AssocSeries* s) {
  const PicpPair pair = MakePicpPair(PairSpec(n, true, true), 0);
  const AssocTiming g = TimeAssociation(pair, slam::AssociationMethod::kGrid, reps);
  const AssocTiming k = TimeAssociation(pair, slam::AssociationMethod::kKdTree, reps);
  nlohmann::json row = {
      {"n_new", pair.moved.size()},          {"n_ref", pair.ref.size()},        {"grid_build_s", g.build_s},
      {"grid_query_s", g.query_s},           {"grid_s", g.build_s + g.query_s}, {"grid_exact_tests", g.exact_tests},
      {"kdtree_build_s", k.build_s},         {"kdtree_query_s", k.query_s},     {"kdtree_s", k.build_s + k.query_s},
      {"kdtree_exact_tests", k.exact_tests}, {"compatible_pairs", g.pairs}};
  s->grid_t.push_back(g.build_s + g.query_s);
  s->grid_pairs.push_back(static_cast<double>(g.pairs));
  s->kd_t.push_back(k.build_s + k.query_s);
  if (n <= brute_max) {
    const AssocTiming b = TimeAssociation(pair, slam::AssociationMethod::kBruteForce, 1);
    row["brute_s"] = b.query_s;
    s->brute_t.push_back(b.query_s);
  }
  // the same sizes on the bumpy relief (with and without the rotational prior): the work per query
  // depends on the local slope, which differs between the small and the large patch
  const PicpPair rp = MakePicpPair(PairSpec(n, true), 0);
  const AssocTiming r = TimeAssociation(rp, slam::AssociationMethod::kGrid, reps);
  const AssocTiming rf = TimeAssociation(MakePicpPair(PairSpec(n), 0), slam::AssociationMethod::kGrid, reps);
  s->relief_t.push_back(r.build_s + r.query_s);
  s->relief_pairs.push_back(static_cast<double>(r.pairs));
  s->relief_full_t.push_back(rf.build_s + rf.query_s);
  s->relief_rows.push_back({{"n_new", rp.moved.size()},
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
  s->rows.push_back(row);
}

// association time against n at a fixed density (the patch grows with n), on a flat seabed, where the
// work per query (the compatible points) is the same at every n: the O(n) check
void BenchAssociation(bool quick, bool verbose, nlohmann::json* out) {
  const std::vector<int> sizes = quick ? std::vector<int>{500, 5000} : std::vector<int>{1000, 10000, 30000};
  const int brute_max = quick ? 5000 : 10000;
  const int reps = quick ? 3 : 5;
  AssocSeries s;
  for (int n : sizes) AssociationAt(n, reps, brute_max, verbose, &s);
  nlohmann::json& o = *out;
  o["association"] = s.rows;
  o["association_relief"] = s.relief_rows;
  o["grid_time_ratio_10x_flat"] = s.grid_t[1] / s.grid_t[0];
  o["grid_pairs_ratio_10x_flat"] = s.grid_pairs[1] / s.grid_pairs[0];
  o["grid_time_per_pair_ratio_10x_flat"] = (s.grid_t[1] / s.grid_pairs[1]) / (s.grid_t[0] / s.grid_pairs[0]);
  o["kdtree_time_ratio_10x"] = s.kd_t[1] / s.kd_t[0];
  if (s.brute_t.size() >= 2) o["brute_time_ratio_10x"] = s.brute_t[1] / s.brute_t[0];
  // on the relief the compatible pairs per query grow with the patch (25.6 at n = 1000, 35 at n = 10000:
  // the small patch has other slopes), so the time per compatible pair tells whether the search is linear
  // (the headline, as the issue defines it: time at 10n over time at n on the bench's relief)
  o["grid_time_ratio_10x"] = s.relief_t[1] / s.relief_t[0];
  o["grid_pairs_ratio_10x"] = s.relief_pairs[1] / s.relief_pairs[0];
  o["grid_time_per_pair_ratio_10x"] = (s.relief_t[1] / s.relief_pairs[1]) / (s.relief_t[0] / s.relief_pairs[0]);
  o["grid_time_ratio_10x_full_prior"] = s.relief_full_t[1] / s.relief_full_t[0];
}

// full registrations on pairs with guesses drawn from P_q0
nlohmann::json BenchRegistration(bool quick) {
  const int pairs = quick ? 3 : 10;
  const int points = quick ? 1500 : 4000;
  double et_sum = 0.0, er_sum = 0.0, et_max = 0.0, nees = 0.0, e0_sum = 0.0;
  std::vector<double> times;
  int converged = 0;
  for (int p = 0; p < pairs; ++p) {
    const PicpPair pair = MakePicpPair(PairSpec(points), 100 + p);
    const double t0 = ThreadCpuSeconds();
    const slam::RegistrationResult r = slam::Register(pair.ref, pair.moved, pair.q0);
    times.push_back(ThreadCpuSeconds() - t0);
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
  return {{"pairs", pairs},
          {"points", points},
          {"mean_time_s", time_sum / pairs},
          {"median_time_s", Median(times)},
          {"mean_initial_error_m", e0_sum / pairs},
          {"mean_translation_error_m", et_sum / pairs},
          {"max_translation_error_m", et_max},
          {"mean_rotation_error_deg", er_sum / pairs},
          {"mean_nees", nees / pairs},
          {"converged", converged}};
}

nlohmann::json BenchPicp(bool quick, bool verbose) {
  nlohmann::json out;
  out["benchmark"] = "picp";
  out["timing"] = "thread CPU time, medians";
  BenchAssociation(quick, verbose, &out);
  out["registration"] = BenchRegistration(quick);
  return out;
}

void PrintPicp(const nlohmann::json& r) {
  const auto& reg = r["registration"];
  std::printf("flat seabed: grid %.2f (pairs ratio %.2f), kdtree %.2f", r["grid_time_ratio_10x_flat"].get<double>(),
              r["grid_pairs_ratio_10x_flat"].get<double>(), r["kdtree_time_ratio_10x"].get<double>());
  if (r.contains("brute_time_ratio_10x")) std::printf(", brute force %.1f", r["brute_time_ratio_10x"].get<double>());
  std::printf(
      "\ngrid_time_ratio_10x %.2f (goal <= 12; relief, pairs ratio %.2f, per pair %.2f), with the "
      "rotational prior %.1f",
      r["grid_time_ratio_10x"].get<double>(), r["grid_pairs_ratio_10x"].get<double>(),
      r["grid_time_per_pair_ratio_10x"].get<double>(), r["grid_time_ratio_10x_full_prior"].get<double>());
  std::printf(
      "\nregistration: %d pairs of %d points, %.1f ms median (thread CPU), error %.1f mm mean (%.1f mm max), "
      "%.3f deg, NEES %.1f, %d converged\n",
      reg["pairs"].get<int>(), reg["points"].get<int>(), 1e3 * reg["median_time_s"].get<double>(),
      1e3 * reg["mean_translation_error_m"].get<double>(), 1e3 * reg["max_translation_error_m"].get<double>(),
      reg["mean_rotation_error_deg"].get<double>(), reg["mean_nees"].get<double>(), reg["converged"].get<int>());
}

}  // namespace

void RegisterPicpBench(CLI::App& app, BenchContext& ctx) {
  auto json = std::make_shared<bool>(false);
  auto quick = std::make_shared<bool>(false);
  CLI::App* picp = app.add_subcommand(
      "picp", "pICP association time against n (support grid, kd-tree, brute force) and registration time/error");
  picp->add_flag("--json", *json, "Print one JSON object to stdout");
  picp->add_flag("--quick", *quick, "Smaller clouds and fewer pairs (a smoke test, not the reported figures)");
  picp->callback([json, quick, &ctx] {
    const nlohmann::json r = BenchPicp(*quick, !*json);
    if (*json)
      std::printf("%s\n", r.dump().c_str());
    else
      PrintPicp(r);
    if (r["grid_time_ratio_10x"].get<double>() > 12.0) ctx.exit_code = 1;
  });
  RegisterPicpRealBench(app, ctx);
}

}  // namespace seatwin::bench
