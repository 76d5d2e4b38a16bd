#include "optics/calib_laser_in_air.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

#include "optics/calib_covariance.h"
#include "optics/calib_laser_path.h"
#include "optics/calib_solve.h"

namespace seatwin::optics {
namespace {

using Vec13 = Eigen::Matrix<double, 13, 1>;

Eigen::Vector3d Log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Eigen::Matrix3d Exp(const Eigen::Vector3d& w) {
  return w.norm() > 0.0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
}

// (A1) for one point
struct InAirResidual {
  Eigen::Matrix3d R0_M, R0_L;
  Eigen::Vector3d t0_M, P, n;
  double step, port_offset, thickness, eta_ag, eta_ga;
  template <class T>
  bool operator()(const T* p, const T* alpha, T* e) const {
    // the mirror at this step: m = R_CM·Rx(s·ρ)·z_M, surface m·(x − t_CM) = δ
    const T th = step * p[0];
    const T z_rot[3] = {T(0.0), -sin(th), cos(th)};
    T m[3], tM[3];
    Rotate(R0_M, p + 2, z_rot, m);
    for (int i = 0; i < 3; ++i) tM[i] = t0_M[i] + p[5] * R0_M(i, 1) + p[6] * R0_M(i, 2);
    // the fan ray from t_CL, reflected, through the port slab (nominal, in air)
    const T fan[3] = {cos(alpha[0]), sin(alpha[0]), T(0.0)};
    T r0[3];
    Rotate(R0_L, p + 10, fan, r0);
    const CalibSlab<T> slab{.n = {T(n[0]), T(n[1]), T(n[2])},
                            .offset = T(port_offset),
                            .thickness = T(thickness),
                            .eta_ag = eta_ag,
                            .eta_go = eta_ga};
    CalibLaserPathError(p + 7, r0, m, CalibDot(m, tM) + p[1], slab, P.data(), e);
    return true;
  }
};

InAirResidual MakeResidual(const LaserProjector& nominal, const InAirLaserPoint& point) {
  const FlatPortGeometry& g = nominal.port().geometry();
  return {.R0_M = nominal.mirror().X_CM.linear(),
          .R0_L = nominal.X_CL().linear(),
          .t0_M = nominal.mirror().X_CM.translation(),
          .P = point.P_C,
          .n = g.normal,
          .step = point.step,
          .port_offset = g.inner_offset_m,
          .thickness = g.thickness_m,
          .eta_ag = g.n_inside / g.n_glass,
          .eta_ga = g.n_glass / g.n_outside};
}

using InAirCost = ceres::AutoDiffCostFunction<InAirResidual, 3, 13, 1>;

using InAirPrior = LaserPriorResidual;  // (A2), calib_laser_path.h

// the model of the 13 parameters
void ToModel(const LaserProjector& nominal, const Vec13& p, InAirLaserResult* out) {
  out->parameters = p;
  out->mirror.step_rad = p(0);
  out->mirror.surface_offset_m = p(1);
  const Eigen::Matrix3d R0_M = nominal.mirror().X_CM.linear();
  out->mirror.X_CM.linear() = R0_M * Exp(p.segment<3>(2));
  out->mirror.X_CM.translation() = nominal.mirror().X_CM.translation() + p(5) * R0_M.col(1) + p(6) * R0_M.col(2);
  out->X_CL.linear() = nominal.X_CL().linear() * Exp(p.segment<3>(10));
  out->X_CL.translation() = p.segment<3>(7);
}

// ---- the closed-form start (Palomer Ch.6 §4.1.2) ----

// (C1)'s test that a step's points span a plane: their rms width across the line ≥ this × their rms length
constexpr double kMinWidthOverLength = 0.1;

struct StepPlane {
  double step;
  Plane3 plane;
};

// the nominal sheet normal at a step: the fan normal z_L reflected on the mirror, to orient the fits
Eigen::Vector3d NominalSheetNormal(const LaserProjector& nominal, double step) {
  const Eigen::Vector3d m = nominal.Mirror(step).plane.normal, z = nominal.X_CL().linear().col(2);
  return z - 2.0 * m.dot(z) * m;
}

// (C1) the least-squares plane of each step's points (smallest singular vector of the centred points); only
// steps whose points span a plane (≥ 2 projection planes: one plane's points of a step are a line). A line
// lies exactly in its projection plane (its points are camera rays ∩ that plane: λ₀ ≈ 0) and its width λ₁ is
// the detector's noise, so the test is the width against the length: λ₁ > kMinWidthOverLength²·λ₂. The old
// bound 1e-6·λ₂ let a noisy line through ((0.12 mm / 95 mm)² = 1.5e-6), whose "sheet" is the projection plane
// (issue 20, quick seeds 2 and 4, whose planes share few steps: the closed form then put the mirror axis 0.4 m
// off and step 2 ended at 18–44 mm rms).
std::vector<StepPlane> FitStepPlanes(const LaserProjector& nominal, const std::vector<InAirLaserPoint>& points) {
  std::map<double, std::vector<Eigen::Vector3d>> by_step;
  for (const InAirLaserPoint& q : points) by_step[q.step].push_back(q.P_C);
  std::vector<StepPlane> out;
  for (const auto& [step, P] : by_step) {
    if (P.size() < 3) continue;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& x : P) c += x;
    c /= static_cast<double>(P.size());
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (const auto& x : P) S += (x - c) * (x - c).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);  // ascending eigenvalues
    if (!(es.eigenvalues()(1) > kMinWidthOverLength * kMinWidthOverLength * es.eigenvalues()(2))) continue;
    Eigen::Vector3d n = es.eigenvectors().col(0);
    if (n.dot(NominalSheetNormal(nominal, step)) < 0.0) n = -n;
    out.push_back({step, {n, n.dot(c)}});
  }
  return out;
}

// (C2) the mirror normals of the steps, m_j ∥ z_L − n_j (the reflection that takes the fan normal z_L to
// the sheet normal n_j), oriented as the nominal's; and the rotation axis, the direction orthogonal to all
// of them (the thesis averages the consecutive sheets' intersection lines: the same when the fan plane
// contains the axis)
std::vector<Eigen::Vector3d> MirrorNormals(const std::vector<StepPlane>& planes, const Eigen::Vector3d& z_L,
                                           const LaserProjector& nominal) {
  std::vector<Eigen::Vector3d> m;
  for (const StepPlane& p : planes) {
    Eigen::Vector3d v = (z_L - p.plane.normal).normalized();
    if (v.dot(nominal.Mirror(p.step).plane.normal) < 0.0) v = -v;
    m.push_back(v);
  }
  return m;
}

Eigen::Vector3d AxisDirection(const std::vector<Eigen::Vector3d>& normals, const Eigen::Vector3d& x_nominal) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& n : normals) S += n * n.transpose();
  const Eigen::Vector3d a = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S).eigenvectors().col(0);
  return a.dot(x_nominal) < 0.0 ? Eigen::Vector3d(-a) : a;
}

// (C3) ρ: the mirror normal turns by ρ per step about the axis; θ_j = θ_0 + ρ·s_j by least squares
double StepAngle(const std::vector<StepPlane>& planes, const std::vector<Eigen::Vector3d>& normals,
                 const Eigen::Vector3d& axis) {
  const Eigen::Vector3d u0 = (normals[0] - normals[0].dot(axis) * axis).normalized();
  double ss = 0.0, st = 0.0, s1 = 0.0, t1 = 0.0;
  for (size_t j = 0; j < planes.size(); ++j) {
    const Eigen::Vector3d u = normals[j] - normals[j].dot(axis) * axis;
    const double th = std::atan2(axis.dot(u0.cross(u)), u0.dot(u)), step = planes[j].step;
    ss += step * step;
    st += step * th;
    s1 += step;
    t1 += th;
  }
  const double k = static_cast<double>(planes.size());
  return (k * st - s1 * t1) / (k * ss - s1 * s1);
}

// (C4) a point of the axis: the point ⟂ the axis nearest to every sheet, Σ(n_j·p − d_j)² (the sheets pass
// through the axis for δ = 0 and a fan plane containing it; the refinement removes the δ-sized bias)
Eigen::Vector3d AxisPoint(const std::vector<StepPlane>& planes, const Eigen::Vector3d& axis,
                          const Eigen::Vector3d& t_nominal) {
  const Eigen::Vector3d b1 = axis.unitOrthogonal(), b2 = axis.cross(b1);
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
  for (const StepPlane& p : planes) {
    const Eigen::Vector2d g(p.plane.normal.dot(b1), p.plane.normal.dot(b2));
    A += g * g.transpose();
    r += g * (p.plane.offset_m - p.plane.normal.dot(axis) * axis.dot(t_nominal));
  }
  const Eigen::Vector2d xy = A.ldlt().solve(r);
  return xy(0) * b1 + xy(1) * b2 + axis.dot(t_nominal) * axis;
}

// (C5) the fan plane: each sheet reflected back on its mirror plane m·x = c, x' = x − 2(m·x − c)m, averaged
Plane3 FanPlane(const std::vector<StepPlane>& planes, const LaserProjector& mirror_only, const Eigen::Vector3d& z_L) {
  Eigen::Vector3d n_sum = Eigen::Vector3d::Zero();
  double d_sum = 0.0;
  for (const StepPlane& p : planes) {
    const Plane3 m = mirror_only.Mirror(p.step).plane;
    const Eigen::Vector3d x0 = p.plane.offset_m * p.plane.normal;
    Eigen::Vector3d n = p.plane.normal - 2.0 * m.normal.dot(p.plane.normal) * m.normal;
    double d = n.dot(x0 - 2.0 * (m.normal.dot(x0) - m.offset_m) * m.normal);
    if (n.dot(z_L) < 0.0) {
      n = -n;
      d = -d;
    }
    n_sum += n;
    d_sum += d;
  }
  const double k = static_cast<double>(planes.size());
  return {n_sum.normalized(), d_sum / k / (n_sum.norm() / k)};
}

}  // namespace

Vec13 InAirLaserParameters(const LaserProjector& nominal, const GalvoMirror& mirror, const Eigen::Isometry3d& X_CL) {
  const Eigen::Matrix3d R0_M = nominal.mirror().X_CM.linear();
  const Eigen::Vector3d t0 = nominal.mirror().X_CM.translation();
  const Eigen::Vector3d axis = mirror.X_CM.linear().col(0);
  // slide t_CM along its own axis into the plane through t0 orthogonal to the nominal axis
  const Eigen::Vector3d d = mirror.X_CM.translation() - t0;
  const Eigen::Vector3d t = mirror.X_CM.translation() - (d.dot(R0_M.col(0)) / axis.dot(R0_M.col(0))) * axis;
  Vec13 p;
  p(0) = mirror.step_rad;
  p(1) = mirror.surface_offset_m;
  p.segment<3>(2) = Log(R0_M.transpose() * mirror.X_CM.linear());
  p(5) = (t - t0).dot(R0_M.col(1));
  p(6) = (t - t0).dot(R0_M.col(2));
  p.segment<3>(7) = X_CL.translation();
  p.segment<3>(10) = Log(nominal.X_CL().linear().transpose() * X_CL.linear());
  return p;
}

void InAirLaserResidual(const LaserProjector& nominal, const InAirLaserPoint& point, const double* params13,
                        double alpha_rad, double* e3, double* J_params, double* J_alpha) {
  InAirCost f(new InAirResidual(MakeResidual(nominal, point)));
  const double* params[2] = {params13, &alpha_rad};
  double* jac[2] = {J_params, J_alpha};
  f.Evaluate(params, e3, (J_params != nullptr || J_alpha != nullptr) ? jac : nullptr);
}

InAirLaserStart InAirLaserClosedForm(const LaserProjector& nominal, const std::vector<InAirLaserPoint>& points) {
  InAirLaserStart out{.mirror = nominal.mirror(), .X_CL = nominal.X_CL(), .ok = false};
  const std::vector<StepPlane> planes = FitStepPlanes(nominal, points);
  if (planes.size() < 3) return out;
  // alternate (C2)–(C5) from the nominal fan normal: each pass's fan plane gives the next pass's mirror normals
  Eigen::Vector3d z_L = nominal.X_CL().linear().col(2);
  for (int pass = 0; pass < 4; ++pass) {
    const std::vector<Eigen::Vector3d> normals = MirrorNormals(planes, z_L, nominal);
    const Eigen::Vector3d axis = AxisDirection(normals, nominal.mirror().X_CM.linear().col(0));
    out.mirror.step_rad = StepAngle(planes, normals, axis);
    // the mirror's zero (its roll about the axis) is held at the nominal: with the laser turned by twice the
    // roll about the axis it gives the same rays (exactly for δ = 0); the refinement's prior (A2) keeps it
    const Eigen::Vector3d m0 = nominal.Mirror(0.0).plane.normal;
    const Eigen::Vector3d z_M = (m0 - m0.dot(axis) * axis).normalized();
    out.mirror.X_CM.linear() << axis, z_M.cross(axis), z_M;
    out.mirror.X_CM.translation() = AxisPoint(planes, axis, nominal.mirror().X_CM.translation());
    const LaserProjector mirror_only(nominal.X_CL(), out.mirror, nominal.port().geometry(), nominal.alpha_begin_rad(),
                                     nominal.alpha_end_rad());
    const Plane3 fan = FanPlane(planes, mirror_only, nominal.X_CL().linear().col(2));
    z_L = fan.normal;
    // the laser frame: z_L the fan normal, x_L the nominal's projected into the fan plane, the origin the
    // nominal's projected onto it (its place within the fan plane needs the stripe's end points, rarely seen)
    const Eigen::Vector3d x0 = nominal.X_CL().linear().col(0);
    const Eigen::Vector3d x_L = (x0 - x0.dot(fan.normal) * fan.normal).normalized();
    out.X_CL.linear() << x_L, fan.normal.cross(x_L), fan.normal;
    const Eigen::Vector3d t0 = nominal.X_CL().translation();
    out.X_CL.translation() = t0 - (fan.normal.dot(t0) - fan.offset_m) * fan.normal;
  }
  out.ok = std::isfinite(out.mirror.step_rad) && out.mirror.step_rad > 0.0;
  return out;
}

namespace {

// adds the point residuals (A1) with their fan-angle blocks; returns how many end groups are observed
int AddPoints(const LaserProjector& nominal, const LaserProjector& start, const std::vector<InAirLaserPoint>& points,
              double* p, std::vector<double>* alpha, double* edges, ceres::Problem* problem) {
  bool seen[2] = {false, false};
  for (size_t k = 0; k < points.size(); ++k) {
    double a = 0.0;
    const LaserRay through = start.RayThrough(points[k].P_C, start.Mirror(points[k].step), &a);
    (*alpha)[k] = through.valid ? a : 0.5 * (edges[0] + edges[1]);
    double* block = points[k].end < 0 ? &edges[0] : points[k].end > 0 ? &edges[1] : &(*alpha)[k];
    if (points[k].end != 0) seen[points[k].end > 0 ? 1 : 0] = true;
    problem->AddResidualBlock(new InAirCost(new InAirResidual(MakeResidual(nominal, points[k]))), nullptr, p, block);
  }
  return (seen[0] ? 1 : 0) + (seen[1] ? 1 : 0);
}

// adds the priors (A2) that are asked for; returns how many residual rows they add
int AddPriors(const LaserProjector& nominal, const InAirLaserOptions& o, double* p, ceres::Problem* problem) {
  const auto weight = [&](double sigma) { return sigma > 0.0 ? o.point_sigma_m / sigma : 0.0; };
  const InAirPrior prior{.R0_L = nominal.X_CL().linear(),
                         .t0_L = nominal.X_CL().translation(),
                         .delta0 = nominal.mirror().surface_offset_m,
                         .w_delta = weight(o.delta_prior_sigma_m),
                         .w_roll = weight(o.mirror_roll_prior_sigma_rad),
                         .w_focal = weight(o.focal_point_prior_sigma_m)};
  const int rows = (prior.w_delta > 0.0 ? 1 : 0) + (prior.w_roll > 0.0 ? 1 : 0) + (prior.w_focal > 0.0 ? 2 : 0);
  if (rows > 0)
    problem->AddResidualBlock(new ceres::AutoDiffCostFunction<InAirPrior, 4, 13>(new InAirPrior(prior)), nullptr, p);
  return rows;
}

}  // namespace

InAirLaserResult CalibrateLaserInAir(const LaserProjector& nominal, const std::vector<InAirLaserPoint>& points,
                                     const InAirLaserOptions& options) {
  InAirLaserResult out;
  InAirLaserStart start{.mirror = nominal.mirror(), .X_CL = nominal.X_CL(), .ok = false};
  if (options.closed_form_start) start = InAirLaserClosedForm(nominal, points);
  if (options.start != nullptr) start = *options.start;
  out.closed_form_ok = start.ok;
  if (!start.ok) start = {.mirror = nominal.mirror(), .X_CL = nominal.X_CL(), .ok = false};
  const LaserProjector start_model(start.X_CL, start.mirror, nominal.port().geometry(), nominal.alpha_begin_rad(),
                                   nominal.alpha_end_rad());
  Vec13 p = InAirLaserParameters(nominal, start.mirror, start.X_CL);
  p(12) = 0.0;  // the gauge: a rotation about z_L only renames α
  std::vector<double> alpha(points.size());
  double edges[2] = {nominal.alpha_begin_rad(), nominal.alpha_end_rad()};
  ceres::Problem problem;
  const int edge_groups = AddPoints(nominal, start_model, points, p.data(), &alpha, edges, &problem);
  const int prior_rows = AddPriors(nominal, options, p.data(), &problem);
  out.points = static_cast<int>(points.size());
  if (!problem.HasParameterBlock(p.data())) throw std::invalid_argument("CalibrateLaserInAir: no point");
  problem.SetManifold(p.data(), new ceres::SubsetManifold(13, {12}));
  int interior = 0;
  for (const auto& q : points) interior += q.end == 0 ? 1 : 0;
  // two residual degrees of freedom a point, one per interior α and observed edge angle, 12 model parameters
  const CalibSolveSummary sum = SolveCalibration(&problem, options.max_iterations,
                                                 2 * out.points - interior - edge_groups - 12 + prior_rows);
  out.iterations = sum.iterations;
  out.converged = sum.converged;
  out.message = sum.message;
  out.final_cost = sum.final_cost;
  out.sigma_hat_m = std::sqrt(sum.sigma2);
  out.rms_m = std::sqrt(2.0 * sum.final_cost / std::max(1, out.points));
  // the first pass's covariance is not wanted when the rescaled pass follows
  const bool again = options.rescale_priors && prior_rows > 0 && sum.sigma2 > 0.0;
  if (options.covariance && !again)
    out.covariance_ok = BlockCovariance<13>(&problem, p.data(), sum.sigma2, &out.covariance);
  ToModel(nominal, p, &out);
  out.alpha_begin_rad = edges[0];
  out.alpha_end_rad = edges[1];
  if (options.rescale_priors && prior_rows > 0 && out.sigma_hat_m > 0.0) {
    const InAirLaserStart again{.mirror = out.mirror, .X_CL = out.X_CL, .ok = true};
    InAirLaserOptions o = options;
    o.start = &again;
    o.point_sigma_m = out.sigma_hat_m;
    o.rescale_priors = false;
    o.closed_form_start = false;
    InAirLaserResult second = CalibrateLaserInAir(nominal, points, o);
    second.closed_form_ok = out.closed_form_ok;
    second.iterations += out.iterations;
    return second;
  }
  return out;
}

}  // namespace seatwin::optics
