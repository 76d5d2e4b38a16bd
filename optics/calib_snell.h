#pragma once
/// @file
/// Templated vector Snell's law for the calibration residuals (automatic differentiation through the ports):
/// out = η·d + (√(1 − η²(1 − c²)) − η·c)·n, η = n1/n2, c = n·d, the unit normal n along the light (c > 0)
/// (docs/physics.md §1.1; the double-only optics/refraction.h is the same law). No total internal reflection
/// check: calibration rays are far from it.

namespace seatwin::optics {

template <class T>
void CalibSnell(const T* d, const T* n, double eta, T* out) {
  using std::sqrt;
  const T c = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
  const T ct = sqrt(1.0 - eta * eta * (1.0 - c * c));
  for (int i = 0; i < 3; ++i) out[i] = eta * d[i] + (ct - eta * c) * n[i];
}

}  // namespace seatwin::optics
