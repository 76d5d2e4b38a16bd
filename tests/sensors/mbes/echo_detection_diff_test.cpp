// Differential test: the one-pass envelope / echo-window detector against the previous implementation
// (reference_echo_detection.h), bit for bit, on random beams of every shape the model produces.
#include <gtest/gtest.h>

#include <vector>

#include "sensors/mbes/echo_detection.h"
#include "sim/rng.h"
#include "tests/sensors/mbes/reference_echo_detection.h"

namespace seatwin::sensors::mbes {
namespace {

// a beam: k patches around range r0 spread over `spread`, optionally a second, separate echo group
std::vector<Scatterer> RandomBeam(sim::Rng* rng, DetectionParams* p) {
  const int k = 1 + static_cast<int>(rng->UniformInt(48));
  const double r0 = rng->Uniform(0.5, 120.0);
  const double spread = rng->Uniform() < 0.5 ? rng->Uniform(0.0, 0.05) : rng->Uniform(0.0, 0.1 * r0);
  const bool two_groups = rng->Uniform() < 0.25;
  const double gap = rng->Uniform(0.0, 0.3);
  std::vector<Scatterer> s;
  for (int j = 0; j < k; ++j) {
    Scatterer x;
    x.range_m = r0 + spread * rng->Uniform(-1.0, 1.0) + (two_groups && j % 3 == 0 ? gap : 0.0);
    x.halfwidth_m = rng->Uniform() < 0.2 ? 0.0 : rng->Uniform(0.0, 0.02 * r0);
    x.u_rad = rng->Uniform(-0.04, 0.04);
    x.intensity = std::pow(10.0, rng->Uniform(-3.0, 3.0));
    x.speckle = rng->Uniform() < 0.1 ? 1.0 : -std::log(rng->UniformOpen0());
    x.speckle_variance = rng->Uniform() < 0.5 ? 1.0 : rng->Uniform(0.01, 1.0);
    s.push_back(x);
  }
  p->bin_m = rng->Uniform(0.003, 0.03);
  p->noise_power = std::pow(10.0, rng->Uniform(-4.0, 0.0));
  p->threshold_power = p->noise_power * std::pow(10.0, rng->Uniform(0.0, 3.0));
  const double kind = rng->Uniform();
  p->kind = kind < 0.2 ? DetectionKind::kAmplitude : kind < 0.4 ? DetectionKind::kPhase : DetectionKind::kBlend;
  p->phase_window_rad = rng->Uniform(0.005, 0.04);
  p->max_bins = rng->Uniform() < 0.3 ? 16 + static_cast<int>(rng->UniformInt(64)) : 256;
  p->speckle_variance = rng->Uniform() < 0.8;
  return s;
}

TEST(EchoDetectionDifferential, OnePassDetectorIsBitIdenticalToTheReference) {
  DetectionScratch scratch;  // reused across beams, as in the model
  int valid = 0, phase = 0, capped = 0;
  for (std::uint64_t i = 0; i < 20000; ++i) {
    sim::Rng rng(11, sim::StreamId("echo_detection_diff"), i);
    DetectionParams p;
    const std::vector<Scatterer> s = RandomBeam(&rng, &p);
    const Detection a = DetectBottom(s, p, &scratch);
    const Detection b = reference::DetectBottom(s, p);
    ASSERT_EQ(a.valid, b.valid) << "beam " << i;
    EXPECT_EQ(a.range_m, b.range_m) << "beam " << i;
    EXPECT_EQ(a.angle_offset_rad, b.angle_offset_rad) << "beam " << i;
    EXPECT_EQ(a.sigma_range_m, b.sigma_range_m) << "beam " << i;
    EXPECT_EQ(a.sigma_angle_rad, b.sigma_angle_rad) << "beam " << i;
    EXPECT_EQ(a.echo_energy, b.echo_energy) << "beam " << i;
    EXPECT_EQ(a.mean_energy, b.mean_energy) << "beam " << i;
    EXPECT_EQ(a.snr, b.snr) << "beam " << i;
    EXPECT_EQ(a.weight_amplitude, b.weight_amplitude) << "beam " << i;
    EXPECT_EQ(a.phase_valid, b.phase_valid) << "beam " << i;
    EXPECT_EQ(a.echo_bins, b.echo_bins) << "beam " << i;
    valid += a.valid;
    phase += a.phase_valid;
    capped += a.echo_bins > 0 && p.max_bins < 256;
  }
  // the random beams exercise dropouts, both estimators and widened bins
  EXPECT_GT(valid, 2000);
  EXPECT_LT(valid, 19000);
  EXPECT_GT(phase, 1000);
  EXPECT_GT(capped, 500);
}

}  // namespace
}  // namespace seatwin::sensors::mbes
