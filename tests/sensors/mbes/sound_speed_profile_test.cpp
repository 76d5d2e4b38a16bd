#include "sensors/mbes/sound_speed_profile.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/error.h"

namespace seatwin::sensors::mbes {
namespace {

SoundSpeedProfileConfig Linear(double c0, double g, double z_max, double layer_m) {
  SoundSpeedProfileConfig c;
  c.depth_m = {0.0, z_max};
  c.temperature_degc = {13.0, 13.0};
  c.salinity_ppt = {38.0, 38.0};
  c.sound_speed_mps = {c0, c0 + g * z_max};
  c.layer_thickness_m = layer_m;
  return c;
}

TEST(SoundSpeedProfile, ConstantIsOneLayer) {
  const SoundSpeedProfile p(SoundSpeedProfileConfig::Constant(1500.0));
  EXPECT_TRUE(p.homogeneous());
  EXPECT_DOUBLE_EQ(p.SpeedAt(-5.0), 1500.0);
  EXPECT_DOUBLE_EQ(p.HarmonicMeanSpeed(0.0, 100.0), 1500.0);
}

TEST(SoundSpeedProfile, MackenzieFromTemperatureAndSalinity) {
  SoundSpeedProfileConfig c;
  c.depth_m = {0.0, 100.0};
  c.temperature_degc = {13.0, 13.0};
  c.salinity_ppt = {38.0, 38.0};
  const SoundSpeedProfile p(c);
  EXPECT_FALSE(p.homogeneous());
  EXPECT_NEAR(p.SpeedAt(50.2), 1504.6, 0.1);
}

TEST(SoundSpeedProfile, ValidateRejectsBadInput) {
  SoundSpeedProfileConfig c;
  c.depth_m = {0.0, 10.0};
  EXPECT_THROW(c.Validate("ssp"), sim::InputError);  // one temperature for two depths
  c.temperature_degc = {13.0, 13.0};
  c.salinity_ppt = {38.0, 38.0};
  EXPECT_NO_THROW(c.Validate("ssp"));
  c.depth_m = {10.0, 0.0};
  try {
    c.Validate("sensors.mbes.sound_speed_profile");
    FAIL();
  } catch (const sim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sensors.mbes.sound_speed_profile.depth_m"), std::string::npos);
  }
}

TEST(SoundSpeedProfile, SnellInvariantHoldsAcrossLayers) {
  const SoundSpeedProfile p(Linear(1480.0, 0.5, 100.0, 2.0));
  Eigen::Vector3d d = Eigen::Vector3d(std::sin(0.9), 0.0, std::cos(0.9));
  const double invariant = std::hypot(d.x(), d.y()) / p.LayerSpeed(1);
  for (int i = 1; i + 1 < p.layer_count(); ++i) {
    d = SoundSpeedProfile::Refract(d, p.LayerSpeed(i), p.LayerSpeed(i + 1));
    EXPECT_NEAR(d.norm(), 1.0, 1e-12);
    EXPECT_NEAR(std::hypot(d.x(), d.y()) / p.LayerSpeed(i + 1), invariant, 1e-15);
  }
  // a ray past its turning angle is reflected
  const Eigen::Vector3d g(std::sin(1.5), 0.0, std::cos(1.5));
  const Eigen::Vector3d t = SoundSpeedProfile::Refract(g, 1480.0, 1600.0);
  EXPECT_DOUBLE_EQ(t.z(), -g.z());
}

TEST(SoundSpeedProfile, HarmonicMeanOfLinearProfile) {
  // ∫ dz / (c0 + g z) = ln(c1/c0)/g; thin layers with mid-depth speeds converge to it (second order)
  const double c0 = 1480.0, g = 0.5, z = 60.0;
  const SoundSpeedProfile p(Linear(c0, g, 100.0, 0.5));
  const double exact = g * z / std::log((c0 + g * z) / c0);
  EXPECT_NEAR(p.HarmonicMeanSpeed(0.0, z), exact, 1e-4);
}

TEST(SoundSpeedProfile, PointAfterTimeFollowsTheCircularArc) {
  // constant gradient c = c0 + g z: sin θ = p c, x(z) = (cos θ0 − cos θ)/(p g),
  // t(z) = ln(tan(θ/2) / tan(θ0/2)) / g (θ from the vertical)
  const double c0 = 1480.0, g = 0.4, z1 = 50.0;
  const SoundSpeedProfile p(Linear(c0, g, 100.0, 0.1));
  for (double theta0 : {0.0, 0.3, 0.8, 1.1}) {
    const Eigen::Vector3d d0(std::sin(theta0), 0.0, std::cos(theta0));
    double x_exact = 0.0, t_exact = z1 / (g)*0.0;
    if (theta0 == 0.0) {
      t_exact = std::log((c0 + g * z1) / c0) / g;
    } else {
      const double pp = std::sin(theta0) / c0;
      const double theta1 = std::asin(pp * (c0 + g * z1));
      x_exact = (std::cos(theta0) - std::cos(theta1)) / (pp * g);
      t_exact = std::log(std::tan(theta1 / 2.0) / std::tan(theta0 / 2.0)) / g;
    }
    const Eigen::Vector3d q = p.PointAfterTime(Eigen::Vector3d::Zero(), d0, t_exact);
    EXPECT_NEAR(q.z(), z1, 2e-3 * z1) << theta0;
    EXPECT_NEAR(q.x(), x_exact, 2e-3 * std::max(1.0, x_exact)) << theta0;
  }
}

}  // namespace
}  // namespace seatwin::sensors::mbes
