// Commands of the multibeam family (registered from main.cpp): `seatwin mbes sigma-study` and
// `seatwin bench mbes`, `seatwin bench mbes-survey` (docs/mbes.md gives the figures and how to read them).
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "render/embree_raw.h"
#include "render/ray_scene.h"
#include "scenarios/scenario.h"
#include "scenes/world_config.h"
#include "sensors/laser/laser_io.h"
#include "sensors/mbes/mbes.h"
#include "sensors/mbes/parallel_for.h"
#include "sim/diagnostics.h"
#include "sim/error.h"
#include "sim/rng.h"
#include "tools/seatwin/command.h"

namespace seatwin::tools {
namespace {

namespace fs = std::filesystem;
using namespace seatwin::sensors::mbes;
using Clock = std::chrono::steady_clock;
constexpr double kDeg = std::numbers::pi / 180.0;

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// a gently undulating seabed heightfield at `altitude_m` below the origin, 0.5 m cells, covering a swath
scenes::Scene Terrain(double altitude_m, double half_across_m, double half_along_m) {
  scenes::Scene s;
  scenes::SceneObject o;
  o.name = "bench_seabed";
  const double cell = 0.5;
  const int nx = static_cast<int>(2 * half_along_m / cell) + 1, ny = static_cast<int>(2 * half_across_m / cell) + 1;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const double x = -half_along_m + i * cell, y = -half_across_m + j * cell;
      const double z = altitude_m + 0.3 * std::sin(x / 5.3) * std::cos(y / 7.1) + 0.2 * std::sin(0.9 * y + 0.3 * x);
      o.mesh.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    }
  }
  for (int i = 0; i + 1 < nx; ++i) {
    for (int j = 0; j + 1 < ny; ++j) {
      const int a = i * ny + j, b = a + 1, c = a + ny, d = c + 1;
      o.mesh.triangles.emplace_back(a, c, b);
      o.mesh.triangles.emplace_back(b, c, d);
    }
  }
  s.objects.push_back(std::move(o));
  return s;
}

// a flat seabed of two triangles at depth z_m
scenes::Scene FlatPlane(double z_m, double half_m) {
  scenes::Scene s;
  scenes::SceneObject o;
  o.name = "flat_seabed";
  const float h = static_cast<float>(half_m), z = static_cast<float>(z_m);
  o.mesh.vertices = {{-h, -h, z}, {h, -h, z}, {h, h, z}, {-h, h, z}};
  o.mesh.triangles = {{0, 2, 1}, {0, 3, 2}};
  s.objects.push_back(std::move(o));
  return s;
}

// ---------------------------------------------------------------------------------------------------------
// seatwin bench mbes

struct BenchCase {
  double range_m;
  int subrays, across, along, threads;
  double pings_per_s = 0.0, ms_per_ping = 0.0, raw_ms = 0.0, ratio = 0.0, ns_per_subray = 0.0;
  double valid_fraction = 0.0;
};

int RunMbesBench(bool json, bool quick, double only_range_m, int only_subrays) {
  const double swath_half = 65.0 * kDeg;
  std::vector<BenchCase> cases;
  const double budget_s = quick ? 0.1 : 1.0;
  for (double range : {10.0, 60.0}) {
    if (only_range_m > 0.0 && range != only_range_m) continue;
    // the outermost beam reaches `range`: altitude = range·cos 65°
    const double altitude = range * std::cos(swath_half);
    const auto scene = render::RayScene::Build(Terrain(altitude, range * std::sin(swath_half) * 1.3 + 5.0, 12.0));
    for (auto [k, na, nb] : {std::tuple{1, 1, 1}, std::tuple{11, 11, 1}, std::tuple{114, 19, 6}}) {
      if (only_subrays > 0 && k != only_subrays) continue;
      MbesConfig c;
      c.beam_count = 512;
      c.subrays_across = na;
      c.subrays_along = nb;
      c.max_range_m = 1.2 * range;
      c.sound_speed_profile = SoundSpeedProfileConfig::Constant(1500.0);
      const MbesModel model(c, MbesMount{});
      sim::TrajectorySample truth;
      for (int threads : {1, 2}) {
        BenchCase bc{range, k, na, nb, threads};
        // the same first-segment rays through IntersectBatch alone, split into the same beam blocks
        std::vector<render::Ray> rays;
        model.LaunchRays(model.TrueSensorPose(truth.X_WB, 0.0, 0.0), &rays);
        std::vector<render::Hit> hits(rays.size());
        const std::size_t per_block = 8 * static_cast<std::size_t>(k);
        auto trace = [&] {
          ParallelFor(threads, rays.size(), per_block, [&](int, std::size_t b, std::size_t e) {
            scene->IntersectBatch(std::span<const render::Ray>(rays.data() + b, e - b),
                                  std::span<render::Hit>(hits.data() + b, e - b));
          });
        };
        // interleaved rounds of pings and raw traces; the fastest round of each counts (the machine is
        // shared, so the minimum is the least disturbed estimate of either)
        MbesState state;
        MbesOutput out = model.Sample(*scene, truth, &state, 1, 0, threads);
        trace();
        const int rounds = quick ? 2 : 7;
        double best_ping = 1e30, best_raw = 1e30;
        std::size_t valid = 0, sampled = 0;
        std::uint64_t index = 1;
        for (int round = 0; round < rounds; ++round) {
          int n = 0;
          const auto t0 = Clock::now();
          double elapsed = 0.0;
          while (n < 2 || elapsed < budget_s / rounds) {
            out = model.Sample(*scene, truth, &state, 1, index++, threads);
            for (auto v : out.ping.valid) valid += v;
            sampled += out.ping.valid.size();
            ++n;
            elapsed = Seconds(t0, Clock::now());
          }
          best_ping = std::min(best_ping, elapsed / n);
          int m = 0;
          const auto r0 = Clock::now();
          double raw_elapsed = 0.0;
          while (m < 2 || raw_elapsed < 0.5 * budget_s / rounds) {
            trace();
            ++m;
            raw_elapsed = Seconds(r0, Clock::now());
          }
          best_raw = std::min(best_raw, raw_elapsed / m);
        }
        bc.ms_per_ping = 1e3 * best_ping;
        bc.pings_per_s = 1.0 / best_ping;
        bc.valid_fraction = static_cast<double>(valid) / static_cast<double>(sampled);
        bc.raw_ms = 1e3 * best_raw;
        bc.ratio = bc.ms_per_ping / bc.raw_ms;
        bc.ns_per_subray = 1e6 * bc.ms_per_ping / static_cast<double>(rays.size());
        cases.push_back(bc);
      }
    }
  }
  // headline figures
  double headline = 0.0, ratio = 0.0;
  for (const BenchCase& b : cases)
    if (b.range_m == 60.0 && b.subrays == 114 && b.threads == 2) {
      headline = b.pings_per_s;
      ratio = b.ratio;
    }
  if (json) {
    nlohmann::json j;
    j["pings_per_s_512x114_60m_2t"] = headline;
    j["cost_per_ray_over_raw"] = ratio;
    j["goals"] = {{"pings_per_s_512x114_60m_2t", ">= 10"}, {"cost_per_ray_over_raw", "<= 2"}};
    j["dave_rtx2080ti_hz"] = {{"512x114_60m", 0.5}, {"512x11_60m", 3.0}, {"512x11_10m", 10.0}};
    j["geometry"] = "512 beams over 130 deg, altitude = range * cos(65 deg) over a 0.5 m heightfield, Embree";
    nlohmann::json rows = nlohmann::json::array();
    for (const BenchCase& b : cases)
      rows.push_back({{"range_m", b.range_m}, {"subrays", b.subrays}, {"grid", std::to_string(b.across) + "x" + std::to_string(b.along)},
                      {"threads", b.threads}, {"pings_per_s", b.pings_per_s}, {"ms_per_ping", b.ms_per_ping},
                      {"raw_intersect_batch_ms", b.raw_ms}, {"cost_over_raw", b.ratio},
                      {"ns_per_subray", b.ns_per_subray}, {"valid_fraction", b.valid_fraction}});
    j["cases"] = rows;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("seatwin bench mbes: 512 beams, 130 deg swath, outermost beam at the stated range\n");
    std::printf("%8s %8s %7s %8s %10s %10s %9s %9s %7s\n", "range_m", "subrays", "threads", "pings/s", "ms/ping",
                "raw_ms", "ratio", "ns/ray", "valid");
    for (const BenchCase& b : cases)
      std::printf("%8.0f %8d %7d %8.1f %10.2f %10.2f %9.2f %9.1f %7.3f\n", b.range_m, b.subrays, b.threads,
                  b.pings_per_s, b.ms_per_ping, b.raw_ms, b.ratio, b.ns_per_subray, b.valid_fraction);
    std::printf("headline: %.1f pings/s at 512x114 / 60 m / 2 threads (goal >= 10; DAVE RTX 2080 Ti: 0.5 Hz), "
                "cost over raw IntersectBatch %.2f (goal <= 2)\n",
                headline, ratio);
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------------------
// seatwin mbes sigma-study

struct SigmaStudyOptions {
  std::string out = "mbes-sigma-study";
  int pings = 10000;
  int beams = 256;
  double altitude_m = 20.0;
  int threads = 2;
};

struct BeamStats {
  double sum = 0.0, sum2 = 0.0, sig2 = 0.0, sig_angle2 = 0.0;
  int n = 0;
};

// runs the flat-seabed Monte Carlo for one config; one row per beam
std::vector<BeamStats> SigmaRun(const MbesConfig& c, const SigmaStudyOptions& o, const render::RayScene& scene) {
  const MbesModel model(c, MbesMount{});
  std::vector<BeamStats> stats(model.beam_angles_rad().size());
  MbesState state;
  for (int k = 0; k < o.pings; ++k) {
    // the altitude varies over 1 m from ping to ping so that quantisation acts as noise
    sim::Rng alt(o.pings, sim::StreamId("mbes.sigma_study.altitude"), static_cast<std::uint64_t>(k));
    sim::TrajectorySample t;
    t.X_WB = sim::MakePose(0, 0, -alt.Uniform(), 0, 0, 0);
    const MbesOutput out = model.Sample(scene, t, &state, 2024, static_cast<std::uint64_t>(k), o.threads);
    for (std::size_t i = 0; i < stats.size(); ++i) {
      if (!out.ping.valid[i]) continue;
      const double e = out.ping.range_m[i] - out.truth.true_range_m[i];
      BeamStats& s = stats[i];
      s.sum += e;
      s.sum2 += e * e;
      s.sig2 += std::pow(out.ping.sigma_range_m[i], 2);
      s.sig_angle2 += std::pow(out.ping.sigma_angle_rad[i], 2);
      ++s.n;
    }
  }
  return stats;
}

void RunSigmaStudy(const SigmaStudyOptions& o) {
  if (o.pings < 10 || o.beams < 2 || o.threads < 1 || !(o.altitude_m > 1.0))
    throw sim::InputError({}, "mbes sigma-study: need --pings >= 10, --beams >= 2, --threads >= 1, --altitude-m > 1");
  fs::create_directories(o.out);
  const fs::path dir(o.out);
  const auto scene = render::RayScene::Build(FlatPlane(o.altitude_m, 20.0 * o.altitude_m));
  MbesConfig all;
  all.beam_count = o.beams;
  all.sound_speed_profile = SoundSpeedProfileConfig::Constant(1500.0);
  MbesConfig no_q = all;
  no_q.range_quantisation = false;
  const auto t0 = Clock::now();
  const std::vector<BeamStats> a = SigmaRun(all, o, *scene);
  const std::vector<BeamStats> b = SigmaRun(no_q, o, *scene);
  const double seconds = Seconds(t0, Clock::now());
  const MbesModel model(all, MbesMount{});
  // per-beam CSV
  std::ofstream os(dir / "mbes_sigma_vs_grazing.csv");
  if (!os) throw sim::InputError({}, "cannot write " + (dir / "mbes_sigma_vs_grazing.csv").string());
  os << "beam,beam_angle_deg,grazing_deg,valid_fraction,bias_m,measured_sigma_m,reported_sigma_m,"
        "reported_sigma_angle_deg,noq_valid_fraction,noq_bias_m,noq_measured_sigma_m,noq_reported_sigma_m\n";
  // per 5° grazing bin, folded over port and starboard
  std::map<int, std::array<double, 6>> bins;  // {Σe²c, Σσ², n, Σe²c noq, Σσ² noq, n noq}
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double beta = model.beam_angles_rad()[i] / kDeg, grazing = 90.0 - std::abs(beta);
    auto col = [&](const BeamStats& s, double* bias, double* meas, double* rep) {
      const double n = std::max(1, s.n);
      *bias = s.sum / n;
      *meas = std::sqrt(std::max(0.0, s.sum2 / n - (*bias) * (*bias)));
      *rep = std::sqrt(s.sig2 / n);
    };
    double ba, ma, ra, bb, mb, rb;
    col(a[i], &ba, &ma, &ra);
    col(b[i], &bb, &mb, &rb);
    os << i << "," << beta << "," << grazing << "," << a[i].n / double(o.pings) << "," << ba << "," << ma << "," << ra
       << "," << std::sqrt(a[i].sig_angle2 / std::max(1, a[i].n)) / kDeg << "," << b[i].n / double(o.pings) << ","
       << bb << "," << mb << "," << rb << "\n";
    auto& bin = bins[static_cast<int>(std::floor(grazing / 5.0))];
    bin[0] += ma * ma * a[i].n;
    bin[1] += ra * ra * a[i].n;
    bin[2] += a[i].n;
    bin[3] += mb * mb * b[i].n;
    bin[4] += rb * rb * b[i].n;
    bin[5] += b[i].n;
  }
  std::ofstream ob(dir / "mbes_sigma_vs_grazing_binned.csv");
  ob << "grazing_lo_deg,grazing_hi_deg,measured_sigma_m,reported_sigma_m,ratio,noq_measured_sigma_m,"
        "noq_reported_sigma_m,noq_ratio\n";
  sensors::laser::PlotSeries s_meas, s_rep, q_meas, q_rep;
  double worst = 0.0;
  for (const auto& [bin, v] : bins) {
    if (v[2] <= 0 || v[5] <= 0) continue;
    const double m = std::sqrt(v[0] / v[2]), r = std::sqrt(v[1] / v[2]);
    const double mq = std::sqrt(v[3] / v[5]), rq = std::sqrt(v[4] / v[5]);
    ob << bin * 5 << "," << bin * 5 + 5 << "," << m << "," << r << "," << r / m << "," << mq << "," << rq << ","
       << rq / mq << "\n";
    worst = std::max({worst, std::abs(r / m - 1.0), std::abs(rq / mq - 1.0)});
    const double g = bin * 5 + 2.5;
    s_meas.x.push_back(g), s_meas.y.push_back(m * 1e3);
    s_rep.x.push_back(g), s_rep.y.push_back(r * 1e3);
    q_meas.x.push_back(g), q_meas.y.push_back(mq * 1e3);
    q_rep.x.push_back(g), q_rep.y.push_back(rq * 1e3);
  }
  // the plot: measured (markers) and reported (lines) σ against grazing angle
  sensors::laser::PlotSpec p;
  p.title = "MBES range error sigma vs grazing, flat seabed " + std::to_string(static_cast<int>(o.altitude_m)) +
            " m, " + std::to_string(o.pings) + " pings";
  p.x_label = "grazing angle (deg)";
  p.y_label = "range error sigma (mm)";
  p.log_y = true;
  s_meas.label = "all noise: measured";
  s_meas.line = false;
  s_meas.rgb = {0.84f, 0.15f, 0.16f};
  s_rep.label = "all noise: reported";
  s_rep.markers = false;
  s_rep.rgb = {0.84f, 0.15f, 0.16f};
  q_meas.label = "no quantisation: measured";
  q_meas.line = false;
  q_meas.rgb = {0.12f, 0.47f, 0.71f};
  q_rep.label = "no quantisation: reported";
  q_rep.markers = false;
  q_rep.rgb = {0.12f, 0.47f, 0.71f};
  p.series = {s_meas, s_rep, q_meas, q_rep};
  const std::string err = sensors::laser::WritePlotPng((dir / "mbes_sigma_vs_grazing.png").string(), p);
  if (!err.empty()) throw sim::InputError({}, err);
  std::printf("mbes sigma study: %d pings x %d beams x 2 configs in %.1f s -> %s\n", o.pings, o.beams, seconds,
              o.out.c_str());
  std::printf("worst |reported/measured - 1| over 5-deg grazing bins: %.3f\n", worst);
}

// ---------------------------------------------------------------------------------------------------------
// seatwin bench mbes-survey: the multibeam of a scenario (default: pockmarks_survey, 256 beams x 35 sub-rays)
// over its own world, pinging along a straight line at the mission's altitude, on the calling thread

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// FNV-1a over the bytes of a float / int array
void HashBytes(const void* data, std::size_t bytes, std::uint64_t* h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) *h = (*h ^ p[i]) * 1099511628211ull;
}

struct SurveyOptions {
  std::string scenario = "scenarios/reference/pockmarks_survey.yaml";
  int pings = 1000;
  int rounds = 3;
  bool json = false;
};

int RunMbesSurveyBench(const SurveyOptions& o) {
  if (o.pings < 1 || o.rounds < 1) throw sim::InputError({}, "--pings", "at least 1", std::to_string(o.pings));
  const scenarios::Scenario sc = scenarios::LoadScenarioFile(o.scenario);
  if (!sc.sensors.mbes) throw sim::InputError({"<" + o.scenario + ">", 0, 0}, "sensors.mbes", "a multibeam", "none");
  sim::Diagnostics diagnostics;
  const scenes::Scene world =
      scenes::BuildWorld(sc.world, sc.random_seed, scenarios::ScenarioBaseDir(o.scenario).string(), &diagnostics);
  if (world.objects.empty()) throw sim::InputError({"<" + o.scenario + ">", 0, 0}, "world", "a scene", "open water");
  const auto scene = render::RayScene::Build(world);
  MbesMount mount;
  mount.X_BS_nominal = sc.sensors.mbes->X_BS.ToPoseVec();
  mount.X_BS_true = sim::Compound(mount.X_BS_nominal, sc.sensors.mbes->X_BS_error.ToPoseVec());
  const MbesModel model(sc.sensors.mbes->model, mount, "mbes", "sensors.mbes");
  // the line: from the mission start along x at 0.8 m/s, the seabed `altitude` below (a vertical ray)
  const double altitude = sc.mission.altitude_m > 0.0 ? sc.mission.altitude_m : 10.0;
  const double step_m = 0.8 / model.config().ping_rate_hz;
  const sim::PoseVec start = sc.mission.start.ToPoseVec();
  std::vector<sim::TrajectorySample> line(static_cast<std::size_t>(o.pings));
  for (int k = 0; k < o.pings; ++k) {
    sim::TrajectorySample& t = line[static_cast<std::size_t>(k)];
    t.t_ns = sim::SecondsToNs(k / model.config().ping_rate_hz);
    t.X_WB = start;
    t.X_WB(0) += step_m * k;
    const render::Hit down = scene->Intersect(render::Ray{Eigen::Vector3d(t.X_WB(0), t.X_WB(1), -1000.0),
                                                          Eigen::Vector3d::UnitZ(), 0.0, 1e4});
    t.X_WB(2) = (down.valid ? down.point_W.z() : 35.0) - altitude;
  }
  // interleaved rounds: the whole ping (TracePing on this thread), then IntersectBatch alone on the same
  // launch rays in the model's blocks of beams; thread CPU time, the least of the rounds
  MbesModel::Workspace workspace;
  const std::size_t block = MbesModel::beams_per_block() * static_cast<std::size_t>(model.subrays_per_beam());
  std::vector<render::Ray> rays;
  std::vector<render::Hit> hits;
  render::RawHits raw_hits;
  const render::RawKernel raw_kernel = render::RawKernelOf(render::BatchOptions{});
  double best_ping = 1e30, best_raw = 1e30, best_embree = 1e30;
  std::uint64_t hash = 1469598103934665603ull, first_hash = 0;
  std::size_t valid = 0, beams = 0, rays_traced = 0;
  for (int round = 0; round < o.rounds; ++round) {
    hash = 1469598103934665603ull;
    valid = beams = rays_traced = 0;
    MbesState state;
    const double t0 = ThreadCpuSeconds();
    for (int k = 0; k < o.pings; ++k) {
      MbesPingStats stats;
      const MbesPingRequest request = model.BeginPing(line[static_cast<std::size_t>(k)], &state, sc.random_seed,
                                                      static_cast<std::uint64_t>(k));
      const MbesOutput out = model.TracePing(*scene, request, &workspace, &stats);
      HashBytes(out.ping.range_m.data(), out.ping.range_m.size() * sizeof(float), &hash);
      HashBytes(out.ping.intensity_db.data(), out.ping.intensity_db.size() * sizeof(float), &hash);
      HashBytes(out.ping.sigma_range_m.data(), out.ping.sigma_range_m.size() * sizeof(float), &hash);
      HashBytes(out.truth.true_range_m.data(), out.truth.true_range_m.size() * sizeof(float), &hash);
      valid += stats.valid_beams;
      beams += out.ping.valid.size();
      rays_traced += stats.rays_traced;
    }
    best_ping = std::min(best_ping, (ThreadCpuSeconds() - t0) / o.pings);
    if (round == 0) first_hash = hash;
    const double r0 = ThreadCpuSeconds();
    for (int k = 0; k < o.pings; ++k) {
      const sim::TrajectorySample& t = line[static_cast<std::size_t>(k)];
      model.LaunchRays(model.TrueSensorPose(t.X_WB, 0.0, 0.0), &rays);
      hits.resize(rays.size());
      for (std::size_t b = 0; b < rays.size(); b += block) {
        const std::size_t e = std::min(rays.size(), b + block);
        scene->IntersectBatch(std::span<const render::Ray>(rays.data() + b, e - b),
                              std::span<render::Hit>(hits.data() + b, e - b));
      }
    }
    best_raw = std::min(best_raw, (ThreadCpuSeconds() - r0) / o.pings);
    // the same rays and blocks through the raw Embree call IntersectBatch makes (no hit records)
    const double e0 = ThreadCpuSeconds();
    for (int k = 0; k < o.pings; ++k) {
      const sim::TrajectorySample& t = line[static_cast<std::size_t>(k)];
      model.LaunchRays(model.TrueSensorPose(t.X_WB, 0.0, 0.0), &rays);
      for (std::size_t b = 0; b < rays.size(); b += block) {
        const std::size_t e = std::min(rays.size(), b + block);
        render::RawIntersect(*scene, std::span<const render::Ray>(rays.data() + b, e - b), raw_kernel, &raw_hits);
      }
    }
    best_embree = std::min(best_embree, (ThreadCpuSeconds() - e0) / o.pings);
  }
  const bool stable = hash == first_hash;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  if (o.json) {
    nlohmann::json j;
    j["scenario"] = o.scenario;
    j["pings"] = o.pings;
    j["rounds"] = o.rounds;
    j["beams"] = model.config().beam_count;
    j["subrays_per_beam"] = model.subrays_per_beam();
    j["triangles"] = scene->triangle_count();
    j["cpu_ms_per_ping"] = 1e3 * best_ping;
    j["raw_intersect_batch_cpu_ms_per_ping"] = 1e3 * best_raw;
    j["raw_embree_cpu_ms_per_ping"] = 1e3 * best_embree;
    j["physics_cpu_ms_per_ping"] = 1e3 * (best_ping - best_raw);
    j["rays_per_ping"] = static_cast<double>(rays_traced) / o.pings;
    j["valid_fraction"] = static_cast<double>(valid) / static_cast<double>(std::max<std::size_t>(beams, 1));
    j["output_hash"] = hex;
    j["deterministic"] = stable;
    j["statistic"] = "least thread CPU time of the rounds, one thread";
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("seatwin bench mbes-survey: %s, %d pings x %d rounds, %d beams x %d sub-rays, %zu triangles\n",
                o.scenario.c_str(), o.pings, o.rounds, model.config().beam_count, model.subrays_per_beam(),
                scene->triangle_count());
    std::printf("  ping (TracePing, 1 thread)   %.3f ms CPU\n", 1e3 * best_ping);
    std::printf("  IntersectBatch of the rays   %.3f ms CPU\n", 1e3 * best_raw);
    std::printf("  raw Embree calls of the same %.3f ms CPU\n", 1e3 * best_embree);
    std::printf("  the rest (physics, records)  %.3f ms CPU\n", 1e3 * (best_ping - best_raw));
    std::printf("  valid beams %.3f, output hash %s%s\n",
                static_cast<double>(valid) / static_cast<double>(std::max<std::size_t>(beams, 1)), hex,
                stable ? "" : " (NOT the same in every round)");
  }
  return stable ? 0 : 1;
}

}  // namespace

void RegisterMbesCommands(CLI::App& app, CLI::App& bench, CommandContext& ctx) {
  auto* mbes = app.add_subcommand("mbes", "Multibeam echosounder studies");
  mbes->require_subcommand(1);
  auto* study = mbes->add_subcommand("sigma-study", "Range-error sigma against grazing angle over a flat seabed "
                                                    "(CSV + PNG): measured vs reported, with and without quantisation");
  auto opt = std::make_shared<SigmaStudyOptions>();
  study->add_option("--out", opt->out, "output directory");
  study->add_option("--pings", opt->pings, "pings per configuration (default 10000)");
  study->add_option("--beams", opt->beams, "beam count (default 256)");
  study->add_option("--altitude-m", opt->altitude_m, "altitude over the seabed (default 20 m)");
  study->add_option("--threads", opt->threads, "threads per ping (default 2)");
  study->callback([opt]() { RunSigmaStudy(*opt); });

  auto* mb = bench.add_subcommand("mbes", "Multibeam: pings/s for 512 beams x {1, 11, 114} sub-rays at 10 and 60 m, "
                                          "1 and 2 threads, cost over raw ray tracing");
  auto json = std::make_shared<bool>(false);
  auto quick = std::make_shared<bool>(false);
  auto only_range = std::make_shared<double>(0.0);
  auto only_subrays = std::make_shared<int>(0);
  mb->add_flag("--json", *json, "print one JSON object");
  mb->add_flag("--quick", *quick, "a shorter run (CI smoke test)");
  mb->add_option("--range-m", *only_range, "only this range (10 or 60)");
  mb->add_option("--subrays", *only_subrays, "only this sub-ray count (1, 11 or 114)");
  mb->callback([json, quick, only_range, only_subrays, &ctx]() {
    ctx.exit_code = RunMbesBench(*json, *quick, *only_range, *only_subrays);
  });

  auto* ms = bench.add_subcommand("mbes-survey", "Multibeam of a scenario over its world (default pockmarks_survey): "
                                                 "CPU per ping on one thread, and of its ray queries alone");
  auto so = std::make_shared<SurveyOptions>();
  ms->add_option("--scenario", so->scenario, "scenario YAML (default scenarios/reference/pockmarks_survey.yaml)");
  ms->add_option("--pings", so->pings, "pings per round (default 1000)");
  ms->add_option("--rounds", so->rounds, "interleaved rounds, the least counts (default 3)");
  ms->add_flag("--json", so->json, "print one JSON object");
  ms->callback([so, &ctx]() { ctx.exit_code = RunMbesSurveyBench(*so); });
}

}  // namespace seatwin::tools
