#pragma once
/// @file
/// Seeded 2-D gradient noise and its fractal sums, pure functions of (seed, x, y): no tables, no state, so
/// any tile of a height field can be evaluated on its own and adjacent tiles agree on their shared edge.
///
/// Gradient noise (Perlin 2002, "Improving noise", with quintic fade) on the unit lattice, with the lattice
/// gradients (one of the 8 axis/diagonal unit vectors) drawn by hashing (seed, i, j) through sim::Mix64. Range ≈ [−1,
/// 1], zero at lattice points.

#include <cstdint>

namespace seatwin::scenes {

/// Gradient noise at (x, y) (lattice units).
double GradientNoise(std::uint64_t seed, double x, double y);

/// Fractional Brownian motion: Σ_k gain^k · noise(seed_k, lacunarity^k · p) / Σ_k gain^k, k < octaves.
/// Range ≈ [−1, 1]. @pre octaves ≥ 1
double Fbm(std::uint64_t seed, double x, double y, int octaves, double lacunarity = 2.0, double gain = 0.5);

/// Ridged multifractal (Musgrave): Σ gain^k · (1 − |noise_k|)² normalised to [0, 1]; sharp crests, the
/// texture of lava flows and ridges. @pre octaves ≥ 1
double Ridged(std::uint64_t seed, double x, double y, int octaves, double lacunarity = 2.0, double gain = 0.5);

}  // namespace seatwin::scenes
