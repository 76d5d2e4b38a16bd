// Current models: a passive vehicle drifts with the water; profile interpolation; Gauss–Markov statistics.
#include "vehicle/current.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/error.h"
#include "vehicle/fossen_model.h"

namespace seatwin::vehicle {
namespace {

TEST(Current, PassiveVehicleDriftsAtTheCurrentVelocity) {
  VehicleConfig c;
  c.linear_damping = {20.0, 20.0, 20.0, 130.0, 130.0, 130.0};
  const FossenModel m(c);
  RigidBodyState x;
  x.X_WB << 0.0, 0.0, 10.0, 0.0, 0.0, 0.7;
  const Eigen::Vector3d v_c(0.0, 0.2, 0.0);
  for (int k = 0; k < 12000; ++k) x = m.StepRk4(x, sim::Vector6d::Zero(), v_c, 0.01);
  const Eigen::Matrix3d R = sim::RotationFromRpy(x.X_WB[3], x.X_WB[4], x.X_WB[5]);
  EXPECT_NEAR((R * x.nu_B.head<3>() - v_c).norm(), 0.0, 1e-4);
  EXPECT_NEAR(x.nu_B.tail<3>().norm(), 0.0, 1e-6);
}

TEST(Current, DepthProfileInterpolatesLinearlyAndClamps) {
  CurrentConfig c;
  c.model = "depth_profile";
  c.profile_depth_m = {0.0, 20.0};
  c.profile_velocity_W_mps = {Eigen::Vector3d(0.4, 0.0, 0.0), Eigen::Vector3d(0.0, 0.2, 0.0)};
  c.Validate();
  const CurrentModel m(c);
  const CurrentState s;
  EXPECT_NEAR((m.Velocity(5.0, s) - Eigen::Vector3d(0.3, 0.05, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((m.Velocity(-3.0, s) - Eigen::Vector3d(0.4, 0.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((m.Velocity(50.0, s) - Eigen::Vector3d(0.0, 0.2, 0.0)).norm(), 0.0, 1e-12);
  c.profile_depth_m = {10.0, 5.0};
  EXPECT_THROW(c.Validate(), sim::InputError);
}

TEST(Current, GaussMarkovHasTheConfiguredStationarySigmaAndCorrelation) {
  CurrentConfig c;
  c.velocity_W_mps = {0.1, 0.0, 0.0};
  c.gauss_markov_sigma_mps = 0.05;
  c.gauss_markov_time_constant_s = 10.0;
  c.gauss_markov_rate_hz = 1.0;
  const CurrentModel m(c);
  CurrentState s;
  const int n = 100000;
  double sum = 0.0, sum2 = 0.0, lag = 0.0, prev = 0.0;
  for (int k = 0; k < n; ++k) {
    m.AdvanceTo(sim::TimeNs(k) * sim::kNsPerSecond, 7, &s);
    const double d = m.Velocity(0.0, s).x() - 0.1;
    sum += d;
    sum2 += d * d;
    if (k > 0) lag += d * prev;
    prev = d;
  }
  EXPECT_EQ(s.updates, n);
  const double sigma = std::sqrt(sum2 / n);
  EXPECT_NEAR(sigma, 0.05, 0.05 * 0.05);
  EXPECT_NEAR(sum / n, 0.0, 0.005);
  // lag-one correlation e^(−Δt/T)
  EXPECT_NEAR(lag / (n - 1) / (sigma * sigma), std::exp(-0.1), 0.03);
  // same seed, same current
  CurrentState a, b;
  m.AdvanceTo(100 * sim::kNsPerSecond, 3, &a);
  m.AdvanceTo(100 * sim::kNsPerSecond, 3, &b);
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace seatwin::vehicle
