#include "scenarios/map_distance.h"

#include <algorithm>
#include <thread>

namespace seatwin::scenarios {

std::vector<double> MapToTruthDistances(const render::RayScene& scene, const std::vector<Eigen::Vector3d>& p_W,
                                        int threads) {
  std::vector<double> dist(p_W.size(), kMapToTruthFar_m);
  const std::size_t n = p_W.size();
  const std::size_t t = std::clamp<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), 1, std::max<std::size_t>(n, 1));
  const std::size_t chunk = (n + t - 1) / t;
  const auto work = [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      // the near radius first, the full one for the rare point beyond
      render::ClosestPoint cp = scene.Closest(p_W[i], kMapToTruthNear_m);
      if (!cp.valid) cp = scene.Closest(p_W[i], kMapToTruthFar_m);
      if (cp.valid) dist[i] = cp.distance_m;
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < t && w * chunk < n; ++w) pool.emplace_back(work, w * chunk, std::min(n, (w + 1) * chunk));
  work(0, std::min(n, chunk));
  for (auto& th : pool) th.join();
  return dist;
}

}  // namespace seatwin::scenarios
