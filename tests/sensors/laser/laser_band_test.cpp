// The band image (docs/laser.md §5.1): the detector on the band finds what it finds on the full image, over
// more than 10⁴ noisy rows of a scene with occlusion and the light curtain; and a band narrower than the K rule
// does not.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "analytic_scene.h"
#include "sensors/laser/laser_image.h"
#include "sensors/laser/laser_stripes.h"

namespace seatwin::sensors::laser {
namespace {

// a wall at 2.5 m, a ball in front of it and a floor slanting across the fan: stripes at several depths, broken
// by occlusion; the default noise, speckle, ambient light and light curtain
testing::AnalyticScene TankCorner() {
  testing::AnalyticScene scene;
  scene.AddPlane(Eigen::Vector3d::UnitZ(), 2.5);
  scene.AddPlane(Eigen::Vector3d(0.0, 1.0, 0.4), 1.2);
  scene.AddSphere(Eigen::Vector3d(-0.15, -0.1, 1.6), 0.25);
  return scene;
}

struct Tally {
  int rows = 0, lit = 0, detected_full = 0, detected_band = 0, different = 0;
  int missed_full = 0, missed_band = 0, false_full = 0, false_band = 0;
  double abs_err_full = 0.0, abs_err_band = 0.0;
  std::size_t formed = 0, pixels = 0;
};

void Count(const StepImage& full, const StepImage& band, PeakDetector det, double thr, Tally* t) {
  for (int row = 0; row < full.height(); ++row) {
    const RowPeak f = DetectRowPeak(full, row, det, thr), b = DetectRowPeak(band, row, det, thr);
    const double truth = full.truth.column_px[row];
    const bool lit = std::isfinite(truth);
    ++t->rows;
    t->lit += lit;
    t->detected_full += f.valid;
    t->detected_band += b.valid;
    t->missed_full += lit && !f.valid;
    t->missed_band += lit && !b.valid;
    t->false_full += f.valid && (!lit || std::abs(f.column_px - truth) > 3.0);
    t->false_band += b.valid && (!lit || std::abs(b.column_px - truth) > 3.0);
    if (lit && f.valid) t->abs_err_full += std::abs(f.column_px - truth);
    if (lit && b.valid) t->abs_err_band += std::abs(b.column_px - truth);
    t->different += f.valid != b.valid || (f.valid && (f.column_px != b.column_px || f.peak_dn != b.peak_dn));
  }
  t->formed += band.band.formed_pixels();
  t->pixels += static_cast<std::size_t>(full.image.width) * full.image.height;
}

constexpr int kImages = 18;
constexpr PeakDetector kDetectors[3] = {PeakDetector::kCentreOfMass, PeakDetector::kGaussian3,
                                        PeakDetector::kBlaisRioux};

// 18 images of 960 × 600 px (the default scanner binned 2 × 2) = 10 800 rows, each formed in full and as its band
// with each margin (−1: the K rule); tally[m][d] for margin m and detector d
std::vector<std::array<Tally, 3>> RunBandAgainstFull(const optics::LaserScannerConfig& c,
                                                     const std::vector<int>& margins_px) {
  const testing::AnalyticScene scene = TankCorner();
  const optics::LaserScannerOptics o = optics::BuildOptics(c);
  std::vector<std::array<Tally, 3>> t(margins_px.size());
  for (int k = 0; k < kImages; ++k) {
    const double step = -1300.0 + 2600.0 * k / (kImages - 1);
    const Eigen::Isometry3d X_WC(Eigen::AngleAxisd(0.04 * (k - kImages / 2), Eigen::Vector3d::UnitY()));
    const StepImage full = RenderStep(c, o, scene, X_WC, step, 5, k);
    for (std::size_t m = 0; m < margins_px.size(); ++m) {
      const StepImage band = RenderStep(c, o, scene, X_WC, step, 5, k, {.band = true, .band_margin_px = margins_px[m]});
      EXPECT_TRUE(band.banded && !full.banded);
      for (int d = 0; d < 3; ++d) Count(full, band, kDetectors[d], c.triangulation.detection_threshold_dn, &t[m][d]);
    }
  }
  return t;
}

double MeanError(const Tally& t, bool band) {
  const int n = band ? t.detected_band - t.false_band : t.detected_full - t.false_full;
  return (band ? t.abs_err_band : t.abs_err_full) / std::max(1, n);
}

// the K rule on all three detectors, and K below it (1 px and 3 px instead of ⌈3σ⌉ + 4): the stripe's flanks are
// cut and the detectors read unformed pixels, so the equality is not a property of any band
TEST(BandImage, DetectionsEqualTheFullImagesAndANarrowerBandDoesNot) {
  const optics::LaserScannerConfig c = BinnedScannerConfig(2, 1024, 1, 25.0);
  const auto t = RunBandAgainstFull(c, {-1, 0, 2});
  for (int d = 0; d < 3; ++d) {
    const Tally& r = t[0][d];
    ASSERT_GE(r.rows, 10000);
    ASSERT_GT(r.detected_full, r.rows / 2);
    EXPECT_EQ(r.different, 0) << "detector " << d << ": of " << r.detected_full << " detections";
    EXPECT_EQ(r.detected_band, r.detected_full);
    EXPECT_EQ(r.missed_band, r.missed_full);
    EXPECT_EQ(r.false_band, r.false_full);
    // the band is a tenth of the image: the stripe, the row ends and the curtain near the laser port, which
    // reaches 86 DN here (threshold 40 DN)
    EXPECT_LT(static_cast<double>(r.formed), 0.15 * static_cast<double>(r.pixels));
  }
  RecordProperty("formed_fraction", std::to_string(static_cast<double>(t[0][0].formed) / t[0][0].pixels));
  RecordProperty("missed_full", t[0][1].missed_full);
  RecordProperty("false_full", t[0][1].false_full);
  // K = 2 px changes the detections of the wider detectors (centre of mass ±3, Blais–Rioux −4…+3) though not
  // their statistics by 5 %: only the equality sees it; K = 0 changes those of every detector (the Gaussian
  // reads ±1 px) and their column error or miss-and-false rate by more than 5 %
  for (const auto& [m, d] : {std::pair{1, 0}, std::pair{1, 1}, std::pair{1, 2}, std::pair{2, 0}, std::pair{2, 2}}) {
    const Tally& r = t[m][d];
    EXPECT_GT(r.different, r.detected_full / 20) << "margin " << m << " detector " << d;
    if (m == 2) continue;
    const double err_full = MeanError(r, false), err_band = MeanError(r, true);
    const double rate_full = static_cast<double>(r.missed_full + r.false_full) / r.lit;
    const double rate_band = static_cast<double>(r.missed_band + r.false_band) / r.lit;
    EXPECT_TRUE(std::abs(err_band / err_full - 1.0) > 0.05 || std::abs(rate_band - rate_full) > 0.05)
        << "margin " << m << " detector " << d << ": " << err_full << " px vs " << err_band << " px";
  }
}

// a strong light curtain (turbid water) that puts false peaks beside the stripe: the band forms where it can
// reach the threshold and finds the same false peaks
TEST(BandImage, CurtainFalsePeaksAreFormedToo) {
  optics::LaserScannerConfig c = BinnedScannerConfig(2, 1024, 1, 25.0);
  c.water.backscatter_per_m_sr = 0.4;
  c.water.backscatter_samples = 32;
  const Tally t = RunBandAgainstFull(c, {-1})[0][1];
  EXPECT_GT(t.false_full, 100);  // the curtain matters here
  EXPECT_EQ(t.different, 0) << "of " << t.detected_full << " detections";
  EXPECT_EQ(t.false_band, t.false_full);
}

}  // namespace
}  // namespace seatwin::sensors::laser
