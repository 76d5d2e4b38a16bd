// pICP against Open3D's point-to-plane ICP and generalized ICP on the same synthetic seabed pairs
// (bench/picp_pairs.h: bumpy relief, 2 cm point noise, initial guesses drawn from P_q0).
// Counters: err_t_mm / err_r_deg (mean error against the true relative pose), ms_per_pair (wall time) and
// cpu_ms_per_pair (process CPU time: all threads; pICP runs on one, Open3D on OpenMP's, so run once more with
// OMP_NUM_THREADS=1 for a like-for-like single-thread comparison). Five repetitions: quote the medians
// (`--benchmark_report_aggregates_only=true`).
// Open3D gets the same initial guess and a correspondence distance of 1 m (≈ 2σ of the prior); its normals
// (point-to-plane) and covariances (GICP) are estimated from 8 / 20 neighbours inside the timed region.
#include <benchmark/benchmark.h>

#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/GeneralizedICP.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>
#include <chrono>
#include <cmath>
#include <ctime>
#include <vector>

#include "bench/picp_pairs.h"
#include "slam/picp.h"

namespace {

using seatwin::bench::PicpPair;
namespace reg = open3d::pipelines::registration;

constexpr int kPairs = 6;
constexpr int kPoints = 4000;

std::vector<PicpPair> MakePairs() {
  seatwin::bench::PicpPairSpec s;
  s.points = kPoints;
  s.spacing_m = 0.3;
  s.relief_m = 1.5;
  s.scale_m = 10.0;
  std::vector<PicpPair> p;
  for (int i = 0; i < kPairs; ++i) p.push_back(seatwin::bench::MakePicpPair(s, 100 + i));
  return p;
}

const std::vector<PicpPair>& Pairs() {
  static const std::vector<PicpPair> pairs = MakePairs();  // bench code: built once, read-only
  return pairs;
}

open3d::geometry::PointCloud ToO3d(const seatwin::slam::PointCloud& c) {
  open3d::geometry::PointCloud o;
  o.points_ = c.points;
  return o;
}

struct Errors {
  double t = 0.0, r = 0.0;
  void Add(const seatwin::sim::PoseVec& est, const seatwin::sim::PoseVec& truth) {
    const seatwin::sim::Vector6d e = seatwin::sim::PoseDifference(est, truth);
    t += e.head<3>().norm();
    r += e.tail<3>().norm();
  }
};

// CPU time of the process (s), all threads
double CpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void Report(benchmark::State& state, const Errors& e, int runs, double seconds, double cpu_seconds) {
  state.counters["err_t_mm"] = 1e3 * e.t / runs;
  state.counters["err_r_deg"] = e.r / runs * 180.0 / M_PI;
  state.counters["ms_per_pair"] = 1e3 * seconds / runs;
  state.counters["cpu_ms_per_pair"] = 1e3 * cpu_seconds / runs;
}

void BM_Picp(benchmark::State& state) {
  Errors e;
  int runs = 0;
  double secs = 0.0, cpu = 0.0;
  for (auto _ : state) {
    for (const PicpPair& p : Pairs()) {
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = CpuSeconds();
      const seatwin::slam::RegistrationResult r = seatwin::slam::Register(p.ref, p.moved, p.q0);
      cpu += CpuSeconds() - c0;
      secs += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      benchmark::DoNotOptimize(r.q);
      e.Add(r.q, p.q_true);
      ++runs;
    }
  }
  Report(state, e, runs, secs, cpu);
}

template <bool kGicp>
void BM_Open3d(benchmark::State& state) {
  Errors e;
  int runs = 0;
  double secs = 0.0, cpu = 0.0;
  const reg::ICPConvergenceCriteria criteria(1e-6, 1e-6, 50);
  for (auto _ : state) {
    for (const PicpPair& p : Pairs()) {
      open3d::geometry::PointCloud target = ToO3d(p.ref), source = ToO3d(p.moved);
      const Eigen::Matrix4d init = seatwin::sim::ToIsometry(p.q0.mean).matrix();
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = CpuSeconds();
      reg::RegistrationResult r;
      if constexpr (kGicp) {
        target.EstimateCovariances(open3d::geometry::KDTreeSearchParamKNN(20));
        source.EstimateCovariances(open3d::geometry::KDTreeSearchParamKNN(20));
        r = reg::RegistrationGeneralizedICP(source, target, 1.0, init, reg::TransformationEstimationForGeneralizedICP(),
                                            criteria);
      } else {
        target.EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(8));
        r = reg::RegistrationICP(source, target, 1.0, init, reg::TransformationEstimationPointToPlane(), criteria);
      }
      cpu += CpuSeconds() - c0;
      secs += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      Eigen::Isometry3d T;
      T.matrix() = r.transformation_;
      e.Add(seatwin::sim::FromIsometry(T), p.q_true);
      ++runs;
    }
  }
  Report(state, e, runs, secs, cpu);
}

BENCHMARK(BM_Picp)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(5);
BENCHMARK(BM_Open3d<false>)
    ->Name("BM_Open3dPointToPlane")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(5);
BENCHMARK(BM_Open3d<true>)->Name("BM_Open3dGicp")->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(5);

}  // namespace

BENCHMARK_MAIN();
