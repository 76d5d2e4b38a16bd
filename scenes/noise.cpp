#include "scenes/noise.h"

#include <cmath>

#include "sim/rng.h"

namespace seatwin::scenes {
namespace {

// quintic fade 6t⁵ − 15t⁴ + 10t³ (C² continuous)
inline double Fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

// dot of the hashed gradient at lattice point (i, j) with the offset (dx, dy): one of 8 unit directions
// (the axes and diagonals, Perlin's 2-D set), chosen by 3 hash bits, so no trigonometry per sample
inline double GradDot(std::uint64_t seed, std::int64_t i, std::int64_t j, double dx, double dy) {
  const std::uint64_t h = sim::Mix64(seed ^ (static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull) ^
                                     (static_cast<std::uint64_t>(j) * 0xC2B2AE3D27D4EB4Full));
  constexpr double s = 0.7071067811865476;
  switch (h >> 61) {
    case 0: return dx;
    case 1: return -dx;
    case 2: return dy;
    case 3: return -dy;
    case 4: return s * (dx + dy);
    case 5: return s * (-dx + dy);
    case 6: return s * (dx - dy);
    default: return s * (-dx - dy);
  }
}

std::uint64_t OctaveSeed(std::uint64_t seed, int k) { return sim::Mix64(seed + 0x632BE59BD9B4E019ull * (k + 1)); }

}  // namespace

double GradientNoise(std::uint64_t seed, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy);
  const double dx = x - fx, dy = y - fy;
  // bilinear blend of the four corner ramps with the fade weights
  const double n00 = GradDot(seed, i, j, dx, dy), n10 = GradDot(seed, i + 1, j, dx - 1, dy);
  const double n01 = GradDot(seed, i, j + 1, dx, dy - 1), n11 = GradDot(seed, i + 1, j + 1, dx - 1, dy - 1);
  const double u = Fade(dx), v = Fade(dy);
  const double nx0 = n00 + u * (n10 - n00), nx1 = n01 + u * (n11 - n01);
  // √2 scales the theoretical range of 2-D gradient noise (±√½) to about ±1
  return 1.4142135623730951 * (nx0 + v * (nx1 - nx0));
}

double Fbm(std::uint64_t seed, double x, double y, int octaves, double lacunarity, double gain) {
  double sum = 0.0, norm = 0.0, amp = 1.0, f = 1.0;
  for (int k = 0; k < octaves; ++k) {
    sum += amp * GradientNoise(OctaveSeed(seed, k), f * x, f * y);
    norm += amp;
    amp *= gain;
    f *= lacunarity;
  }
  return sum / norm;
}

double Ridged(std::uint64_t seed, double x, double y, int octaves, double lacunarity, double gain) {
  double sum = 0.0, norm = 0.0, amp = 1.0, f = 1.0;
  for (int k = 0; k < octaves; ++k) {
    const double r = 1.0 - std::abs(GradientNoise(OctaveSeed(seed, k), f * x, f * y));
    sum += amp * r * r;
    norm += amp;
    amp *= gain;
    f *= lacunarity;
  }
  return sum / norm;
}

}  // namespace seatwin::scenes
