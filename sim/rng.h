#pragma once
/// @file
/// Counter-based randomness: every random value is a pure function of (seed, stream id, index, draw).
///
/// There is no global generator and no hidden state shared between samples. A sensor takes its stream id
/// from its name (`StreamId("mbes")`), and for sample k builds `Rng rng(seed, stream, k)`; the draws of that
/// sample are then `rng.Normal()`, `rng.Uniform()`, … in a fixed order. Because nothing depends on which
/// thread evaluates a sample or in what order, results are identical at any thread count.
///
/// The bits come from a SplitMix64-style finaliser over a hash of the four counters (Steele, Lea & Flood
/// 2014; the counter-based idea of Salmon et al. 2011, "Parallel random numbers: as easy as 1, 2, 3").

#include <cstdint>
#include <string_view>

namespace seatwin::sim {

/// 64-bit stream id from a name (FNV-1a), stable across platforms and runs.
constexpr std::uint64_t StreamId(std::string_view name) {
  std::uint64_t h = 14695981039346656037ull;
  for (char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

/// The mixing function: a bijective 64-bit hash.
constexpr std::uint64_t Mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/// The draws of one sample: a pure function of (seed, stream, index); successive calls advance a draw
/// counter local to this object.
class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stream, std::uint64_t index)
      : key_(Mix64(Mix64(Mix64(seed) ^ stream) ^ index)) {}

  /// The next 64 random bits.
  std::uint64_t NextU64() { return Mix64(key_ ^ Mix64(draw_++)); }

  /// Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

  /// Uniform in (0, 1]: safe for log().
  double UniformOpen0() { return (static_cast<double>(NextU64() >> 11) + 1.0) * 0x1.0p-53; }

  /// Standard normal N(0, 1) (Box–Muller; each call uses two uniforms, no cached spare, so the draw
  /// sequence stays a pure function of the counters).
  double Normal();

  /// N(mean, sigma²).
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }

  /// Uniform integer in [0, n). @pre n > 0
  std::uint64_t UniformInt(std::uint64_t n) { return NextU64() % n; }

  /// True with probability p.
  bool Bernoulli(double p) { return Uniform() < p; }

  /// Number of draws made so far.
  std::uint64_t draws() const { return draw_; }

 private:
  std::uint64_t key_;
  std::uint64_t draw_ = 0;
};

}  // namespace seatwin::sim
