// Thrust curves, first-order response, allocation and saturation.
#include "vehicle/thrusters.h"

#include <gtest/gtest.h>

#include <cmath>

namespace seatwin::vehicle {
namespace {

TEST(Thrusters, AllocationReproducesAnAchievableWrench) {
  const ThrusterSet t(Girona500Thrusters());
  sim::Vector6d tau_d;
  tau_d << 40.0, -15.0, 25.0, 0.0, 5.0, -8.0;  // roll is not actuated on the Girona 500
  ThrusterState s = t.InitialState();
  s.rotor = t.Allocate(tau_d);
  EXPECT_NEAR((t.Wrench(s) - tau_d).norm(), 0.0, 1e-9);
}

TEST(Thrusters, PureSurgeSharesEquallyAndRollIsUnactuated) {
  const ThrusterSet t(Girona500Thrusters());
  sim::Vector6d tau_d = sim::Vector6d::Zero();
  tau_d[0] = 100.0;
  const std::vector<double> cmd = t.Allocate(tau_d);
  EXPECT_NEAR(cmd[0], cmd[1], 1e-12);
  EXPECT_NEAR(t.ThrustCurve(0, cmd[0]), 50.0, 1e-9);
  EXPECT_NEAR(cmd[2], 0.0, 1e-12);
  EXPECT_NEAR(cmd[4], 0.0, 1e-12);
  EXPECT_NEAR(t.allocation().row(3).norm(), 0.0, 1e-12);
}

TEST(Thrusters, SaturationClipsEachThrusterToItsMaximum) {
  const ThrusterSet t(Girona500Thrusters());
  sim::Vector6d tau_d = sim::Vector6d::Zero();
  tau_d[0] = 1000.0;  // more than 2 × 154 N
  tau_d[2] = 20.0;
  ThrusterState s = t.InitialState();
  s.rotor = t.Allocate(tau_d);
  EXPECT_DOUBLE_EQ(s.rotor[0], 1.0);
  const sim::Vector6d tau = t.Wrench(s);
  EXPECT_NEAR(tau[0], 2.0 * 154.0, 1e-9);
  EXPECT_NEAR(tau[2], 20.0, 1e-9);  // heave unaffected by the surge saturation
}

TEST(Thrusters, FirstOrderResponseReaches63PercentAfterOneTimeConstant) {
  const ThrusterSet t(Girona500Thrusters());
  ThrusterState s = t.InitialState();
  const std::vector<double> cmd(5, 1.0);
  for (int k = 0; k < 20; ++k) t.Advance(cmd, 0.01, &s);  // 0.2 s = τ
  EXPECT_NEAR(s.rotor[0], 1.0 - std::exp(-1.0), 1e-12);
}

TEST(Thrusters, InverseCurveRoundTripsAndIsAsymmetric) {
  std::vector<ThrusterConfig> c(1);
  c[0].max_thrust_forward_n = 100.0;
  c[0].max_thrust_reverse_n = 60.0;
  const ThrusterSet t(c);
  for (double f : {-60.0, -30.0, -1.0, 0.0, 2.0, 50.0, 100.0})
    EXPECT_NEAR(t.ThrustCurve(0, t.InverseCurve(0, f)), f, 1e-9);
  EXPECT_DOUBLE_EQ(t.InverseCurve(0, -200.0), -1.0);
  EXPECT_NEAR(t.ThrustCurve(0, -1.0), -60.0, 1e-12);
}

}  // namespace
}  // namespace seatwin::vehicle
