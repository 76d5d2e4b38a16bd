#pragma once
/// @file
/// A flat viewport: two parallel interfaces (inside medium | glass | outside medium) in the sensor frame
/// (the camera frame C of the laser scanner), after Palomer Ch.4 §4.1.3–4.1.4 (Ω = {π, t}) and
/// docs/physics.md §1.3.
///
/// Geometry: unit normal n pointing from the inside (air, where the camera and laser are) to the outside
/// (water). The inner interface π₀ is {p : n·p = inner_offset_m}, the outer π₁ {p : n·p = inner_offset_m +
/// thickness_m}. Indices n_a (inside), n_g (glass), n_w (outside); the in-air mode of the scanner simply
/// sets n_w = n_a.

#include <Eigen/Core>

#include "optics/refraction.h"

namespace seatwin::optics {

/// Physical description of a flat port (frame C, metres, dimensionless indices).
struct FlatPortGeometry {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, inside → outside
  double inner_offset_m = 0.01;                       ///< n·p of the inner interface π₀
  double thickness_m = 0.01;                          ///< glass thickness t (> 0)
  double n_inside = 1.0003;                           ///< air
  double n_glass = 1.49;                              ///< PMMA
  double n_outside = 1.34;                            ///< sea water at 532 nm
};

/// Result of tracing a ray from the inside through both interfaces.
struct PortTrace {
  bool valid = false;  ///< false: misses the port (parallel / backwards) or total internal reflection
  bool tir = false;    ///< true when a refraction was totally reflected
  Eigen::Vector3d inner_point = Eigen::Vector3d::Zero();  ///< hit on π₀
  Ray3 glass;                                             ///< the ray inside the glass, from inner_point
  Ray3 outside;                                           ///< the ray in the outside medium, from the hit on π₁
};

/// Result of the forward (point → inside direction) solve.
struct PortProjection {
  bool valid = false;                                     ///< false: the point is not beyond the outer interface
  Eigen::Vector3d dir_inside = Eigen::Vector3d::UnitZ();  ///< unit direction leaving the centre, inside
  Eigen::Vector3d outer_point = Eigen::Vector3d::Zero();  ///< where the path crosses π₁ (water side)
  double invariant = 0.0;                                 ///< the Snell invariant s = n_k·sin θ_k
  int iterations = 0;       ///< evaluations of G used (≤ 6; Gauss–Newton: its iterations)
  double residual_m = 0.0;  ///< |G(τ)| at the last evaluation, before the final step (radial miss, m)
};

/// A flat port with its derived planes. Immutable, cheap to copy.
class FlatPort {
 public:
  explicit FlatPort(const FlatPortGeometry& geometry);

  const FlatPortGeometry& geometry() const { return g_; }
  Plane3 inner_plane() const { return {g_.normal, g_.inner_offset_m}; }
  Plane3 outer_plane() const { return {g_.normal, g_.inner_offset_m + g_.thickness_m}; }

  /// Traces a ray that starts inside (n·origin < inner offset) through π₀ and π₁ with vector Snell.
  PortTrace TraceOut(const Ray3& inside) const;

  /// The inside direction from `centre` whose refracted path reaches the outside point `p` (both frame C).
  ///
  /// The Snell invariant s = n_k·sin θ_k (docs/physics.md §1.3) keeps the path in the plane of n and p; with
  /// z = n·(p − c), ρ the radial distance, D the axial distance from c to π₀ and W = z − D − t the water
  /// leg, the layers' radial offsets add up to ρ: D·tan θ_a + t·tan θ_g + W·tan θ_w = ρ (docs/physics.md
  /// (1.3a)). The unknown is u = tan θ_m in the least dense layer m; every other layer's tangent is then
  /// tan θ_k = r_k u/√(1 + k_k u²) with r_k = n_m/n_k ≤ 1, k_k = 1 − r_k² ≥ 0 (bounded and concave), so
  ///   G(u) = Σ_k h_k·tan θ_k(u) − ρ
  /// is increasing and concave with no asymptote, G(0) < 0 ≤ G(ρ/h_m), also at grazing incidence.
  /// Initial guess: in the water tangent τ, the water leg exact and the thin layers by the series
  /// tan θ_k ≈ (n_w/n_k)τ(1 − ½κτ² + ⅜κ²τ⁴), κ = 1 − (n_w/n_k)², about the paraxial root. Halley's method,
  /// safeguarded by bisection inside the bracket, stops after a step below 1e-5·(1 + u) (cubic
  /// convergence: the error is then below rounding): one evaluation (two square roots) over the
  /// scanner's image, at most 6 (measured up to 5e-4 rad from grazing).
  /// @pre centre inside (n·c < inner offset).
  PortProjection ProjectInward(const Eigen::Vector3d& centre, const Eigen::Vector3d& p) const;

  /// Baseline for the benchmark only: the same projection by Gauss–Newton on the 2-D tangent of the
  /// inside direction (COLMAP FLATPORT style) with a forward-difference Jacobian (2 extra traces per
  /// iteration, h = 1e-8) and ProjectInward's stopping rule: stop after a step below the size at which
  /// the convergence puts the next error below rounding (1e-8·(1 + |x|) for quadratic convergence), without
  /// evaluating the residual after it (at most 100 iterations). `residual_m` is |r| before the final step.
  PortProjection ProjectInwardGaussNewton(const Eigen::Vector3d& centre, const Eigen::Vector3d& p) const;

 private:
  /// The point in port-aligned cylindrical coordinates about the axis through the centre (docs/laser.md (2.1)).
  struct AxialFrame {
    double D = 0.0, T = 0.0, W = 0.0;              ///< axial heights of the inside, glass and outside legs, m
    double rho = 0.0;                              ///< radial distance of p from the axis, m
    Eigen::Vector3d er = Eigen::Vector3d::Zero();  ///< radial unit vector
  };
  /// The layers' tangents at u and their first two derivatives in u (docs/laser.md (2.2)).
  struct LayerTangents {
    double t[3] = {0.0, 0.0, 0.0}, d1[3] = {0.0, 0.0, 0.0}, d2[3] = {0.0, 0.0, 0.0};
  };
  /// The safeguarded Halley iteration's end state (docs/laser.md (2.4)).
  struct HalleyState {
    double u = 0.0, du = 0.0, g = 0.0;
    int iterations = 0;
    LayerTangents at_last;  ///< the layers' tangents at the last evaluation (u − du)
  };
  /// Initial guess of u from the water tangent τ: the paraxial root corrected once by the series (2.3).
  double InitialTangent(const AxialFrame& f) const;
  /// tan θ_k(u) = r_k u/√(1 + κ_k u²) for every layer, with derivatives (2.2).
  LayerTangents TangentsAt(double u) const;
  /// Safeguarded Halley on G(u) = Σ h_k tan θ_k(u) − ρ (2.1, (1.3a)) inside the bracket [0, ρ/h_m] (2.4).
  HalleyState SolveRadialBalance(const AxialFrame& f, double u0) const;
  /// The inside direction and the outer-interface crossing from the solved u (2.5).
  PortProjection PathFromTangent(const Eigen::Vector3d& centre, const AxialFrame& f, const HalleyState& s) const;

  FlatPortGeometry g_;
  Plane3 inner_, outer_;
  int least_dense_ = 0;                  ///< layer (0 inside, 1 glass, 2 outside) of the unknown tangent
  double layer_r_[3] = {1.0, 1.0, 1.0};  ///< n_m/n_k: tan θ_k = r u/√(1 + k u²) with u = tan θ_m
  double layer_k_[3] = {0.0, 0.0, 0.0};  ///< 1 − r²
  double guess_r_[2] = {1.0, 1.0};       ///< n_w/n_k of the inside and glass layers (initial guess)
  double guess_k_[2] = {0.0, 0.0};
  double water_r_ = 1.0, water_k_ = 0.0;  ///< n_w/n_m, 1 − r²: τ = tan θ_w → u
};

}  // namespace seatwin::optics
