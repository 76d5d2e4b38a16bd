#include "render/ray_bench.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <thread>

#include "render/embree_raw.h"
#include "sim/assert.h"
#include "sim/rng.h"

namespace seatwin::render {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr std::size_t kChunk = 58368;  // one multibeam ping per IntersectBatch call

struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
};

Box BoundsOf(const scenes::Scene& scene) {
  Box b;
  for (const auto& o : scene.objects)
    for (const auto& v : o.mesh.vertices) {
      b.lo = b.lo.cwiseMin(v.cast<double>());
      b.hi = b.hi.cwiseMax(v.cast<double>());
    }
  if (!(b.lo.array() <= b.hi.array()).all()) b.lo = b.hi = Eigen::Vector3d::Zero();
  return b;
}

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Timing {
  double wall_s = 0.0;
  double cpu_s = 0.0;  // summed over the threads: time actually spent running (robust to a loaded machine)
};

// runs `work(begin, end)` over [0, n) split into `threads` contiguous shares
Timing TimeSplit(std::size_t n, int threads, const std::function<void(std::size_t, std::size_t)>& work) {
  std::vector<double> cpu(static_cast<std::size_t>(std::max(threads, 1)), 0.0);
  auto run = [&](int k) {
    const std::size_t b = n * static_cast<std::size_t>(k) / static_cast<std::size_t>(threads);
    const std::size_t e = n * static_cast<std::size_t>(k + 1) / static_cast<std::size_t>(threads);
    const double c0 = ThreadCpuSeconds();
    work(b, e);
    cpu[static_cast<std::size_t>(k)] = ThreadCpuSeconds() - c0;
  };
  const auto t0 = std::chrono::steady_clock::now();
  if (threads <= 1) {
    run(0);
  } else {
    std::vector<std::thread> pool;
    for (int k = 0; k < threads; ++k) pool.emplace_back(run, k);
    for (auto& t : pool) t.join();
  }
  Timing t;
  t.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (double c : cpu) t.cpu_s += c;
  return t;
}

// the median (the mean of the middle two for an even count); @pre !v.empty()
double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

std::vector<Ray> MakeFanRays(const scenes::Scene& scene, int pings, int beams, int subrays) {
  const Box b = BoundsOf(scene);
  const Eigen::Vector3d c = 0.5 * (b.lo + b.hi);
  const double z0 = b.lo.z() - 10.0;
  const double track = 0.6 * (b.hi.x() - b.lo.x());
  std::vector<Ray> rays;
  rays.reserve(static_cast<std::size_t>(pings) * beams * subrays);
  for (int p = 0; p < pings; ++p) {
    const double x = c.x() - 0.5 * track + track * (p + 0.5) / pings;
    for (int i = 0; i < beams; ++i) {
      const double across = (-65.0 + 130.0 * i / std::max(1, beams - 1)) * kPi / 180.0;
      for (int j = 0; j < subrays; ++j) {
        const double along = (-0.75 + 1.5 * j / std::max(1, subrays - 1)) * kPi / 180.0;
        Ray r;
        r.origin_W = Eigen::Vector3d(x, c.y(), z0);
        r.dir_W = Eigen::Vector3d(std::sin(along), std::sin(across) * std::cos(along),
                                  std::cos(across) * std::cos(along))
                      .normalized();
        rays.push_back(r);
      }
    }
  }
  return rays;
}

std::vector<Ray> MakeRandomRays(const scenes::Scene& scene, std::size_t n, std::uint64_t seed) {
  const Box b = BoundsOf(scene);
  const Eigen::Vector3d c = 0.5 * (b.lo + b.hi), h = 0.45 * (b.hi - b.lo);
  std::vector<Ray> rays(n);
  for (std::size_t i = 0; i < n; ++i) {
    sim::Rng rng(seed, sim::StreamId("bench.random_rays"), i);
    Ray& r = rays[i];
    r.origin_W = Eigen::Vector3d(rng.Uniform(c.x() - h.x(), c.x() + h.x()), rng.Uniform(c.y() - h.y(), c.y() + h.y()),
                                 b.lo.z() - rng.Uniform(0.0, 10.0));
    // uniform on the spherical cap within 78° of nadir (+z)
    const double cos_max = std::cos(78.0 * kPi / 180.0);
    const double cz = rng.Uniform(cos_max, 1.0), phi = rng.Uniform(0.0, 2 * kPi);
    const double s = std::sqrt(std::max(0.0, 1.0 - cz * cz));
    r.dir_W = Eigen::Vector3d(s * std::cos(phi), s * std::sin(phi), cz);
  }
  return rays;
}

RayThroughput MeasureRays(const RayScene& scene, std::span<const Ray> rays, bool coherent, int threads, int repeats) {
  SEATWIN_DEMAND(repeats >= 1 && threads >= 1);
  const std::size_t n = rays.size();
  const BatchOptions exact{coherent, BatchKernel::kAuto, HitPrecision::kExact};
  const BatchOptions fast{coherent, BatchKernel::kAuto, HitPrecision::kFloat};
  const RawKernel raw_kernel = RawKernelOf(exact);
  // one ping-sized output per thread share, reused from call to call (as a sensor reuses its ping
  // buffer): Hit records for the API, Embree records for raw; each its own allocation (no false sharing)
  std::vector<std::vector<Hit>> hits(static_cast<std::size_t>(threads), std::vector<Hit>(kChunk));
  std::vector<std::unique_ptr<RawHits>> raw(static_cast<std::size_t>(threads));
  for (auto& r : raw) r = std::make_unique<RawHits>();
  auto share_of = [n, threads](std::size_t b) {
    return std::min(static_cast<std::size_t>(threads) - 1,
                    static_cast<std::size_t>(static_cast<double>(b) * threads / static_cast<double>(n) + 0.5));
  };
  auto api_batch_with = [&](const BatchOptions& options) {
    return [&, options](std::size_t b, std::size_t e) {
      std::vector<Hit>& out = hits[share_of(b)];
      for (std::size_t s = b; s < e; s += kChunk) {
        const std::size_t m = std::min(kChunk, e - s);
        scene.IntersectBatch(rays.subspan(s, m), std::span<Hit>(out).first(m), options);
      }
    };
  };
  const auto api_batch = api_batch_with(fast);
  const auto api_batch_exact = api_batch_with(exact);
  auto raw_batch = [&](std::size_t b, std::size_t e) {
    RawHits* out = raw[share_of(b)].get();
    for (std::size_t s = b; s < e; s += kChunk) RawIntersect(scene, rays.subspan(s, std::min(kChunk, e - s)), raw_kernel, out);
  };
  auto api_single_with = [&](bool exact_hits) {
    return [&, exact_hits](std::size_t b, std::size_t e) {
      std::vector<Hit>& out = hits[share_of(b)];
      for (std::size_t s = b; s < e; s += kChunk) {
        const std::size_t m = std::min(kChunk, e - s);
        if (exact_hits)
          for (std::size_t i = 0; i < m; ++i) out[i] = scene.Intersect(rays[s + i]);
        else
          for (std::size_t i = 0; i < m; ++i) out[i] = scene.IntersectFloat(rays[s + i]);
      }
    };
  };
  const auto api_single = api_single_with(false);
  const auto api_single_exact = api_single_with(true);
  auto raw_single = [&](std::size_t b, std::size_t e) {
    RawHits* out = raw[share_of(b)].get();
    for (std::size_t s = b; s < e; s += kChunk)
      RawIntersect(scene, rays.subspan(s, std::min(kChunk, e - s)), RawKernel::kIntersect1Loop, out);
  };
  // the hit fraction, from one pass (which also warms the caches)
  std::size_t valid = 0;
  for (std::size_t s = 0; s < n; s += kChunk) {
    const std::size_t m = std::min(kChunk, n - s);
    scene.IntersectBatch(rays.subspan(s, m), std::span<Hit>(hits[0]).first(m), exact);
    for (std::size_t i = 0; i < m; ++i) valid += hits[0][i].valid ? 1 : 0;
  }
  TimeSplit(n, threads, raw_batch);
  TimeSplit(n, threads, raw_single);
  // interleaved repetitions: each times raw and the API paths back to back (the machine is shared)
  std::vector<double> ab, abx, rb, as, asx, rs, ab_wall, rb_wall, r_b, r_bx, r_s, r_sx;
  for (int k = 0; k < repeats; ++k) {
    const Timing t_rb = TimeSplit(n, threads, raw_batch);
    const Timing t_ab = TimeSplit(n, threads, api_batch);
    const Timing t_abx = TimeSplit(n, threads, api_batch_exact);
    const Timing t_rs = TimeSplit(n, threads, raw_single);
    const Timing t_as = TimeSplit(n, threads, api_single);
    const Timing t_asx = TimeSplit(n, threads, api_single_exact);
    rb.push_back(t_rb.cpu_s);
    ab.push_back(t_ab.cpu_s);
    abx.push_back(t_abx.cpu_s);
    rs.push_back(t_rs.cpu_s);
    as.push_back(t_as.cpu_s);
    asx.push_back(t_asx.cpu_s);
    rb_wall.push_back(t_rb.wall_s);
    ab_wall.push_back(t_ab.wall_s);
    r_b.push_back(t_ab.cpu_s / t_rb.cpu_s);
    r_bx.push_back(t_abx.cpu_s / t_rb.cpu_s);
    r_s.push_back(t_as.cpu_s / t_rs.cpu_s);
    r_sx.push_back(t_asx.cpu_s / t_rs.cpu_s);
  }
  RayThroughput out;
  out.rays = n;
  out.threads = threads;
  out.hit_fraction = n > 0 ? static_cast<double>(valid) / static_cast<double>(n) : 0.0;
  const double mr = static_cast<double>(n) * 1e-6;
  // throughput with `threads` cores to ourselves: rays per (CPU seconds / threads)
  out.api_batch_mrays_s = mr * threads / Median(ab);
  out.api_batch_exact_mrays_s = mr * threads / Median(abx);
  out.raw_batch_mrays_s = mr * threads / Median(rb);
  out.api_single_mrays_s = mr * threads / Median(as);
  out.api_single_exact_mrays_s = mr * threads / Median(asx);
  out.raw_single_mrays_s = mr * threads / Median(rs);
  out.api_batch_wall_mrays_s = mr / Median(ab_wall);
  out.raw_batch_wall_mrays_s = mr / Median(rb_wall);
  out.batch_ratio = Median(r_b);
  out.batch_exact_ratio = Median(r_bx);
  out.single_ratio = Median(r_s);
  out.single_exact_ratio = Median(r_sx);
  return out;
}

double MeasureKernel(const RayScene& scene, std::span<const Ray> rays, BatchKernel kernel, bool coherent, int threads,
                     int repeats) {
  const std::size_t shares = static_cast<std::size_t>(std::max(threads, 1));
  std::vector<std::vector<Hit>> hits(shares, std::vector<Hit>(kChunk));
  const BatchOptions options{coherent, kernel};
  const std::size_t n = rays.size();
  auto work = [&](std::size_t b, std::size_t e) {
    std::vector<Hit>& out = hits[std::min(shares - 1, b * shares / std::max<std::size_t>(n, 1))];
    for (std::size_t s = b; s < e; s += kChunk) {
      const std::size_t m = std::min(kChunk, e - s);
      scene.IntersectBatch(rays.subspan(s, m), std::span<Hit>(out).first(m), options);
    }
  };
  std::vector<double> cpu;
  for (int k = 0; k < std::max(repeats, 1); ++k)
    cpu.push_back(TimeSplit(n, threads, work).cpu_s / static_cast<double>(shares));
  return static_cast<double>(n) * 1e-6 / Median(cpu);
}

}  // namespace seatwin::render
