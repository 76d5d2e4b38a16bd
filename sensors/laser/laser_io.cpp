#include "sensors/laser/laser_io.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace seatwin::sensors::laser {
namespace {

std::string WriteTyped(const std::string& path, int w, int h, int c, OIIO::TypeDesc type, const void* data) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) return "cannot create an image writer for " + path + ": " + OIIO::geterror();
  OIIO::ImageSpec spec(w, h, c, type);
  if (!out->open(path, spec)) return "cannot open " + path + ": " + out->geterror();
  if (!out->write_image(type, data)) return "cannot write " + path + ": " + out->geterror();
  if (!out->close()) return "cannot close " + path + ": " + out->geterror();
  return "";
}

// a blue → green → yellow colour map on t ∈ [0, 1]
Eigen::Vector3f ColourMap(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const Eigen::Vector3f c0(0.27f, 0.00f, 0.33f), c1(0.13f, 0.57f, 0.55f), c2(0.99f, 0.91f, 0.14f);
  return t < 0.5 ? Eigen::Vector3f(c0 + (c1 - c0) * float(2.0 * t)) : Eigen::Vector3f(c1 + (c2 - c1) * float(2.0 * t - 1.0));
}

// "nice" tick positions over [lo, hi]
std::vector<double> Ticks(double lo, double hi, int target) {
  std::vector<double> t;
  const double span = hi - lo;
  if (!(span > 0.0)) return {lo};
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  return t;
}

std::string Label(double v) {
  char buf[32];
  if (v != 0.0 && (std::abs(v) >= 1e4 || std::abs(v) < 1e-2)) std::snprintf(buf, sizeof buf, "%.0e", v);
  else std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

struct Canvas {
  int w, h;
  std::vector<float> px;  // rgb
  void Put(int x, int y, const Eigen::Vector3f& c) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    float* p = &px[3 * (static_cast<size_t>(y) * w + x)];
    p[0] = c.x();
    p[1] = c.y();
    p[2] = c.z();
  }
  void Dot(double x, double y, int r, const Eigen::Vector3f& c) {
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) Put(static_cast<int>(std::lround(x)) + dx, static_cast<int>(std::lround(y)) + dy, c);
  }
  void Line(double x0, double y0, double x1, double y1, int r, const Eigen::Vector3f& c) {
    const int n = static_cast<int>(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))) + 1;
    for (int i = 0; i <= n; ++i) Dot(x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * i / n, r, c);
  }
};

}  // namespace

std::string WriteExr(const std::string& path, int width, int height, int channels, const float* data) {
  return WriteTyped(path, width, height, channels, OIIO::TypeDesc::FLOAT, data);
}

std::string WritePng(const std::string& path, int width, int height, int channels, const float* data,
                     float white, bool sixteen_bit) {
  const size_t n = static_cast<size_t>(width) * height * channels;
  const double top = sixteen_bit ? 65535.0 : 255.0;
  auto q = [&](float v) { return std::clamp(std::lround(v / white * top), 0l, static_cast<long>(top)); };
  if (sixteen_bit) {
    std::vector<std::uint16_t> buf(n);
    for (size_t i = 0; i < n; ++i) buf[i] = static_cast<std::uint16_t>(q(data[i]));
    return WriteTyped(path, width, height, channels, OIIO::TypeDesc::UINT16, buf.data());
  }
  std::vector<std::uint8_t> buf(n);
  for (size_t i = 0; i < n; ++i) buf[i] = static_cast<std::uint8_t>(q(data[i]));
  return WriteTyped(path, width, height, channels, OIIO::TypeDesc::UINT8, buf.data());
}

std::string WritePlotPng(const std::string& path, const PlotSpec& plot) {
  const int W = plot.width_px, H = plot.height_px;
  bool has_colour = false;
  double cmin = 1e300, cmax = -1e300;
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  auto ty = [&](double y) { return plot.log_y ? std::log10(std::max(y, 1e-300)) : y; };
  for (const auto& s : plot.series) {
    for (size_t i = 0; i < s.x.size(); ++i) {
      xmin = std::min(xmin, s.x[i]);
      xmax = std::max(xmax, s.x[i]);
      ymin = std::min(ymin, ty(s.y[i]));
      ymax = std::max(ymax, ty(s.y[i]));
    }
    for (double c : s.colour_value) {
      has_colour = true;
      cmin = std::min(cmin, c);
      cmax = std::max(cmax, c);
    }
  }
  if (xmin > xmax) return "empty plot";
  if (xmax - xmin < 1e-300) xmax = xmin + 1.0;
  if (ymax - ymin < 1e-300) ymax = ymin + 1.0;
  const double ypad = 0.05 * (ymax - ymin);
  ymin -= ypad;
  ymax += ypad;
  if (plot.log_y) {
    ymin = std::floor(ymin);
    ymax = std::ceil(ymax);
  }
  const int L = 100, R = has_colour ? 110 : 30, T = 50, B = 70;
  Canvas cv{W, H, std::vector<float>(static_cast<size_t>(W) * H * 3, 1.0f)};
  auto X = [&](double x) { return L + (x - xmin) / (xmax - xmin) * (W - L - R); };
  auto Y = [&](double y) { return H - B - (ty(y) - ymin) / (ymax - ymin) * (H - T - B); };
  auto Yt = [&](double t) { return H - B - (t - ymin) / (ymax - ymin) * (H - T - B); };
  const Eigen::Vector3f black(0.f, 0.f, 0.f), grid(0.88f, 0.88f, 0.88f);
  // grid and ticks
  std::vector<std::pair<double, std::string>> xt, yt;
  for (double t : Ticks(xmin, xmax, 8)) xt.push_back({t, Label(t)});
  if (plot.log_y) {
    for (double e = ymin; e <= ymax + 1e-9; e += std::max(1.0, std::round((ymax - ymin) / 8.0)))
      yt.push_back({e, "1e" + Label(e)});
  } else {
    for (double t : Ticks(ymin, ymax, 8)) yt.push_back({t, Label(t)});
  }
  for (const auto& [t, s] : xt) cv.Line(X(t), T, X(t), H - B, 0, grid);
  for (const auto& [t, s] : yt) cv.Line(L, Yt(t), W - R, Yt(t), 0, grid);
  // data
  for (const auto& s : plot.series) {
    for (size_t i = 0; i < s.x.size(); ++i) {
      const Eigen::Vector3f c = s.colour_value.size() == s.x.size()
                                    ? ColourMap((s.colour_value[i] - cmin) / std::max(1e-300, cmax - cmin))
                                    : s.rgb;
      if (s.line && i + 1 < s.x.size()) cv.Line(X(s.x[i]), Y(s.y[i]), X(s.x[i + 1]), Y(s.y[i + 1]), 1, c);
      if (s.markers) cv.Dot(X(s.x[i]), Y(s.y[i]), 3, c);
    }
  }
  // frame and colour bar
  cv.Line(L, T, W - R, T, 0, black);
  cv.Line(L, H - B, W - R, H - B, 0, black);
  cv.Line(L, T, L, H - B, 0, black);
  cv.Line(W - R, T, W - R, H - B, 0, black);
  if (has_colour)
    for (int y = T; y <= H - B; ++y) cv.Line(W - R + 20, y, W - R + 40, y, 0, ColourMap(1.0 - double(y - T) / (H - T - B)));
  // text
  OIIO::ImageBuf buf(OIIO::ImageSpec(W, H, 3, OIIO::TypeDesc::FLOAT), cv.px.data());
  const float ink[3] = {0.f, 0.f, 0.f};
  auto text = [&](int x, int y, const std::string& s, int size, OIIO::ImageBufAlgo::TextAlignX ax) {
    OIIO::ImageBufAlgo::render_text(buf, x, y, s, size, "DejaVuSans", ink, ax);
  };
  using AX = OIIO::ImageBufAlgo::TextAlignX;
  for (const auto& [t, s] : xt) text(static_cast<int>(X(t)), H - B + 22, s, 15, AX::Center);
  for (const auto& [t, s] : yt) text(L - 8, static_cast<int>(Yt(t)) + 5, s, 15, AX::Right);
  text(W / 2, 30, plot.title, 20, AX::Center);
  text((L + W - R) / 2, H - 20, plot.x_label, 17, AX::Center);
  text(10, T - 12, plot.y_label, 17, AX::Left);
  if (has_colour) {
    text(W - R + 45, T + 10, Label(cmax), 13, AX::Left);
    text(W - R + 45, H - B, Label(cmin), 13, AX::Left);
    text(W - R + 10, T - 12, plot.colour_label, 14, AX::Left);
  }
  int ly = T + 22 + static_cast<int>(plot.legend_top_fraction * (H - T - B));
  for (const auto& s : plot.series) {
    if (s.label.empty()) continue;
    const float c[3] = {s.rgb.x(), s.rgb.y(), s.rgb.z()};
    OIIO::ImageBufAlgo::render_text(buf, L + 15, ly, s.label, 15, "DejaVuSans", c);
    ly += 20;
  }
  std::vector<std::uint8_t> out(static_cast<size_t>(W) * H * 3);
  std::vector<float> f(static_cast<size_t>(W) * H * 3);
  buf.get_pixels(OIIO::ROI(0, W, 0, H, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, f.data());
  for (size_t i = 0; i < f.size(); ++i) out[i] = static_cast<std::uint8_t>(std::clamp(std::lround(f[i] * 255.0f), 0l, 255l));
  return WriteTyped(path, W, H, 3, OIIO::TypeDesc::UINT8, out.data());
}

std::string WritePly(const std::string& path, const std::vector<PlyColumn>& columns, const std::string& comment) {
  const size_t n = columns.empty() ? 0 : columns.front().values.size();
  for (const auto& c : columns)
    if (c.values.size() != n) return "PLY columns of different lengths";
  std::ofstream os(path, std::ios::binary);
  if (!os) return "cannot open " + path;
  os << "ply\nformat binary_little_endian 1.0\n";
  if (!comment.empty()) os << "comment " << comment << "\n";
  os << "element vertex " << n << "\n";
  for (const auto& c : columns) os << "property " << (c.is_int ? "int" : "double") << " " << c.name << "\n";
  os << "end_header\n";
  // rows, little-endian (the build targets are little-endian)
  std::vector<char> row;
  for (size_t i = 0; i < n; ++i) {
    row.clear();
    for (const auto& c : columns) {
      char b[8];
      if (c.is_int) {
        const std::int32_t v = static_cast<std::int32_t>(c.values[i]);
        std::memcpy(b, &v, 4);
        row.insert(row.end(), b, b + 4);
      } else {
        std::memcpy(b, &c.values[i], 8);
        row.insert(row.end(), b, b + 8);
      }
    }
    os.write(row.data(), static_cast<std::streamsize>(row.size()));
  }
  return os ? "" : "write failed: " + path;
}

}  // namespace seatwin::sensors::laser
