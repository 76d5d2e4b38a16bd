// The row-peak detector (laser_image.h, docs/physics.md §3.4) on a full image and on a band.
#include <algorithm>
#include <cmath>

#include "sensors/laser/laser_image.h"

namespace seatwin::sensors::laser {
namespace {

// the row's background: the median of its two m-px ends (m = min(16, W/4)); `I(x)` the row's DN
template <class Pixel>
double RowBackground(const Pixel& I, int W) {
  float ends[32];
  const int m = std::min(16, W / 4);
  for (int k = 0; k < m; ++k) {
    ends[k] = I(k);
    ends[m + k] = I(W - 1 - k);
  }
  std::nth_element(ends, ends + m, ends + 2 * m);
  return ends[m];
}

// the sub-pixel refinement about the maximum pixel ip of value I(ip), when it exceeds the background by the
// threshold
template <class Pixel>
RowPeak RefinePeak(const Pixel& I, int W, int ip, double bg, PeakDetector detector, double threshold_dn) {
  RowPeak out;
  out.peak_dn = I(ip);
  if (I(ip) - bg < threshold_dn || ip < 5 || ip > W - 6) return out;
  auto s = [&](int x) { return std::max(0.0, static_cast<double>(I(x)) - bg); };
  switch (detector) {
    case PeakDetector::kCentreOfMass: {
      double sw = 0.0, sx = 0.0;
      for (int x = ip - 3; x <= ip + 3; ++x) {
        sw += s(x);
        sx += s(x) * x;
      }
      if (sw <= 0.0) return out;
      out.column_px = sx / sw;
      break;
    }
    case PeakDetector::kGaussian3: {
      const double lm = std::log(std::max(s(ip - 1), 1e-6)), l0 = std::log(std::max(s(ip), 1e-6)),
                   lp = std::log(std::max(s(ip + 1), 1e-6));
      const double den = lm - 2.0 * l0 + lp;
      if (!(den < 0.0)) return out;
      out.column_px = ip + 0.5 * (lm - lp) / den;
      break;
    }
    case PeakDetector::kBlaisRioux: {
      auto g = [&](int k) { return (s(k - 2) + s(k - 1)) - (s(k + 1) + s(k + 2)); };
      bool found = false;
      for (int k = ip - 2; k <= ip + 1 && !found; ++k) {
        const double gk = g(k), g1 = g(k + 1);
        if (gk <= 0.0 && g1 > 0.0) {
          out.column_px = k + (-gk) / (g1 - gk);
          found = true;
        }
      }
      if (!found) return out;
      break;
    }
  }
  out.valid = true;
  return out;
}

}  // namespace

RowPeak DetectRowPeak(const LaserImage& image, int row, PeakDetector detector, double threshold_dn) {
  const int W = image.width;
  const float* row_dn = &image.dn[static_cast<size_t>(row) * W];
  auto I = [row_dn](int x) { return row_dn[x]; };
  const int ip = static_cast<int>(std::max_element(row_dn, row_dn + W) - row_dn);
  return RefinePeak(I, W, ip, RowBackground(I, W), detector, threshold_dn);
}

RowPeak DetectRowPeak(const BandImage& band, int row, PeakDetector detector, double threshold_dn) {
  const int W = band.width;
  auto I = [&band, row](int x) { return band.At(x, row); };
  // the first maximum over the formed pixels, in column order
  int ip = 0;
  float best = -1.0f;
  for (size_t s = band.row_first[row]; s < band.row_first[row + 1]; ++s) {
    const BandImage::Segment& seg = band.segments[s];
    for (int u = seg.begin; u < seg.end; ++u)
      if (band.dn[seg.offset + (u - seg.begin)] > best) {
        best = band.dn[seg.offset + (u - seg.begin)];
        ip = u;
      }
  }
  return RefinePeak(I, W, ip, RowBackground(I, W), detector, threshold_dn);
}

RowPeak DetectRowPeak(const StepImage& step, int row, PeakDetector detector, double threshold_dn) {
  return step.banded ? DetectRowPeak(step.band, row, detector, threshold_dn)
                     : DetectRowPeak(step.image, row, detector, threshold_dn);
}

}  // namespace seatwin::sensors::laser
