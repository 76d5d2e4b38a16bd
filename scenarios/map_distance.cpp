#include "scenarios/map_distance.h"

#include <algorithm>
#include <thread>

namespace seatwin::scenarios {

namespace {

// fn(begin, end) over [0, count) in `threads` contiguous chunks, the calling thread taking the first
template <class Fn>
void ParallelChunks(std::size_t count, int threads, const Fn& fn) {
  const std::size_t t = std::clamp<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), 1, std::max<std::size_t>(count, 1));
  const std::size_t chunk = (count + t - 1) / t;
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < t && w * chunk < count; ++w)
    pool.emplace_back([&fn, w, chunk, count] { fn(w * chunk, std::min(count, (w + 1) * chunk)); });
  fn(0, std::min(count, chunk));
  for (auto& th : pool) th.join();
}

// the reference search: the near radius, then the full one
render::ClosestPoint TwoRadii(const render::RayScene& scene, const Eigen::Vector3d& p) {
  render::ClosestPoint cp = scene.Closest(p, kMapToTruthNear_m);
  if (!cp.valid) cp = scene.Closest(p, kMapToTruthFar_m);
  return cp;
}

}  // namespace

std::vector<double> MapToTruthDistances(const render::RayScene& scene, const std::vector<Eigen::Vector3d>& p_W,
                                        int threads) {
  std::vector<double> dist(p_W.size(), kMapToTruthFar_m);
  ParallelChunks(p_W.size(), threads, [&](std::size_t begin, std::size_t end) {
    const Eigen::Vector3d* prev = nullptr;  // the previous point of this chunk with a valid distance
    double prev_d = 0;
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3d& p = p_W[i];
      render::ClosestPoint cp;
      // a radius from the neighbour's answer (widened by a relative 1e-9 against its rounding)
      if (prev != nullptr) {
        const double r = (prev_d + (p - *prev).norm()) * (1.0 + 1e-9) + 1e-9;
        if (r < kMapToTruthNear_m) cp = scene.Closest(p, r);
      }
      if (!cp.valid) cp = TwoRadii(scene, p);
      if (cp.valid) {
        dist[i] = cp.distance_m;
        prev = &p, prev_d = cp.distance_m;
      } else {
        prev = nullptr;
      }
    }
  });
  return dist;
}

std::vector<double> MapToTruthDistancesTwoRadii(const render::RayScene& scene, const std::vector<Eigen::Vector3d>& p_W,
                                                int threads) {
  std::vector<double> dist(p_W.size(), kMapToTruthFar_m);
  ParallelChunks(p_W.size(), threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const render::ClosestPoint cp = TwoRadii(scene, p_W[i]);
      if (cp.valid) dist[i] = cp.distance_m;
    }
  });
  return dist;
}

}  // namespace seatwin::scenarios
