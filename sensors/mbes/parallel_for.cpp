#include "sensors/mbes/parallel_for.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace seatwin::sensors::mbes {

void ParallelFor(int threads, std::size_t count, std::size_t block,
                 const std::function<void(int, std::size_t, std::size_t)>& body) {
  const std::size_t blocks = (count + block - 1) / block;
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(blocks)));
  std::atomic<std::size_t> next{0};
  // each worker takes the next free block until none is left
  auto work = [&](int worker) {
    for (std::size_t b = next.fetch_add(1); b < blocks; b = next.fetch_add(1))
      body(worker, b * block, std::min(count, (b + 1) * block));
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(n - 1));
  for (int w = 1; w < n; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
}

}  // namespace seatwin::sensors::mbes
