// Commands of the slam family (registered from main.cpp):
//   seatwin bench picp [--json] [--quick]
// The Open3D side-by-side comparison on the same pairs is the separate bench/picp_open3d target
// (SEATWIN_BUILD_BENCH=ON), so that the seatwin executable never depends on Open3D.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/picp_pairs.h"
#include "slam/association.h"
#include "slam/picp.h"
#include "tools/seatwin/command.h"

namespace seatwin::tools {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// the pairs every figure is measured on: bumpy relief, 2 cm point noise, the default P_q0; with
// `translation_prior` the prior has no rotational part, so that every point's gate ellipsoid has the same
// size whatever the patch extent (the rotational part grows the ellipsoids with the lever arm, ∝ √n)
bench::PicpPairSpec PairSpec(int points, bool translation_prior = false) {
  bench::PicpPairSpec s;
  if (translation_prior) s.P_q0.bottomRightCorner<3, 3>().setZero();
  s.points = points;
  s.spacing_m = 0.3;
  s.relief_m = 1.5;
  s.scale_m = 10.0;
  return s;
}

// build + one association pass over all new points (best of `reps`)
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
  t.build_s = t.query_s = 1e30;
  for (int r = 0; r < reps; ++r) {
    const double cell = method == slam::AssociationMethod::kGrid ? slam::AutoGridCell(pair.ref, C, 7.8147) : 0.0;
    const auto t0 = Clock::now();
    const slam::Associator a(pair.ref, 7.8147, method, cell);
    t.build_s = std::min(t.build_s, Seconds(t0));
    slam::Associations out;
    const auto t1 = Clock::now();
    a.Associate(m, C, &out);
    t.query_s = std::min(t.query_s, Seconds(t1));
    t.exact_tests = out.exact_tests;
    t.pairs = out.ref.size();
  }
  return t;
}

nlohmann::json BenchPicp(bool quick, bool verbose) {
  nlohmann::json out;
  out["benchmark"] = "picp";
  // association time against n (fixed density: the patch grows with n)
  const std::vector<int> sizes = quick ? std::vector<int>{500, 5000} : std::vector<int>{1000, 10000, 30000};
  const int brute_max = quick ? 5000 : 10000;
  nlohmann::json rows = nlohmann::json::array();
  std::vector<double> grid_t, kd_t, brute_t;
  std::vector<double> grid_full_t;
  for (int n : sizes) {
    const bench::PicpPair pair = bench::MakePicpPair(PairSpec(n, true), 0);
    const bench::PicpPair pair_full = bench::MakePicpPair(PairSpec(n), 0);
    const AssocTiming gf = TimeAssociation(pair_full, slam::AssociationMethod::kGrid, 1);
    grid_full_t.push_back(gf.build_s + gf.query_s);
    const AssocTiming g = TimeAssociation(pair, slam::AssociationMethod::kGrid, 3);
    const AssocTiming k = TimeAssociation(pair, slam::AssociationMethod::kKdTree, 3);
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
                          {"compatible_pairs", g.pairs},
                          {"grid_full_prior_s", gf.build_s + gf.query_s}};
    grid_t.push_back(g.build_s + g.query_s);
    kd_t.push_back(k.build_s + k.query_s);
    if (n <= brute_max) {
      const AssocTiming b = TimeAssociation(pair, slam::AssociationMethod::kBruteForce, 1);
      row["brute_s"] = b.query_s;
      brute_t.push_back(b.query_s);
    }
    if (verbose)
      std::fprintf(stdout, "association n=%zu: grid %.4f s, kd-tree %.4f s%s\n", pair.moved.size(),
                   g.build_s + g.query_s, k.build_s + k.query_s,
                   row.contains("brute_s") ? (", brute " + std::to_string(row["brute_s"].get<double>()) + " s").c_str()
                                           : "");
    rows.push_back(row);
  }
  out["association"] = rows;
  out["grid_time_ratio_10x"] = grid_t[1] / grid_t[0];
  out["kdtree_time_ratio_10x"] = kd_t[1] / kd_t[0];
  out["grid_time_ratio_10x_full_prior"] = grid_full_t[1] / grid_full_t[0];
  if (brute_t.size() >= 2) out["brute_time_ratio_10x"] = brute_t[1] / brute_t[0];

  // full registrations on pairs with guesses drawn from P_q0
  const int pairs = quick ? 3 : 10;
  const int points = quick ? 1500 : 4000;
  double time_sum = 0.0, et_sum = 0.0, er_sum = 0.0, et_max = 0.0, nees = 0.0, e0_sum = 0.0;
  int converged = 0;
  for (int p = 0; p < pairs; ++p) {
    const bench::PicpPair pair = bench::MakePicpPair(PairSpec(points), 100 + p);
    const auto t0 = Clock::now();
    const slam::RegistrationResult r = slam::Register(pair.ref, pair.moved, pair.q0);
    time_sum += Seconds(t0);
    const sim::Vector6d e = sim::PoseDifference(r.q, pair.q_true);
    et_sum += e.head<3>().norm();
    et_max = std::max(et_max, e.head<3>().norm());
    er_sum += e.tail<3>().norm() * 180.0 / M_PI;
    e0_sum += sim::PoseDifference(pair.q0.mean, pair.q_true).head<3>().norm();
    nees += e.dot(r.covariance.ldlt().solve(e));
    converged += r.termination == slam::PicpTermination::kConverged ? 1 : 0;
  }
  out["registration"] = {{"pairs", pairs},
                         {"points", points},
                         {"mean_time_s", time_sum / pairs},
                         {"mean_initial_error_m", e0_sum / pairs},
                         {"mean_translation_error_m", et_sum / pairs},
                         {"max_translation_error_m", et_max},
                         {"mean_rotation_error_deg", er_sum / pairs},
                         {"mean_nees", nees / pairs},
                         {"converged", converged}};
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
      std::printf("grid_time_ratio_10x %.2f (goal <= 12), kdtree %.2f", r["grid_time_ratio_10x"].get<double>(),
                  r["kdtree_time_ratio_10x"].get<double>());
      if (r.contains("brute_time_ratio_10x")) std::printf(", brute force %.1f", r["brute_time_ratio_10x"].get<double>());
      std::printf(", grid with the rotational prior %.1f", r["grid_time_ratio_10x_full_prior"].get<double>());
      std::printf("\nregistration: %d pairs of %d points, %.3f s mean, error %.1f mm mean (%.1f mm max), %.3f deg, "
                  "NEES %.1f, %d converged\n",
                  reg["pairs"].get<int>(), reg["points"].get<int>(), reg["mean_time_s"].get<double>(),
                  1e3 * reg["mean_translation_error_m"].get<double>(), 1e3 * reg["max_translation_error_m"].get<double>(),
                  reg["mean_rotation_error_deg"].get<double>(), reg["mean_nees"].get<double>(),
                  reg["converged"].get<int>());
    }
    if (r["grid_time_ratio_10x"].get<double>() > 12.0) ctx.exit_code = 1;
  });
}

}  // namespace seatwin::tools
