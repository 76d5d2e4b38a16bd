#include "sensors/laser/laser_io.h"

#include <algorithm>
#include <cmath>

#include "render/image_io.h"

namespace seatwin::sensors::laser {

std::vector<float> DisplayTone(const LaserImage& image, float white_dn) {
  const float max_dn = image.dn.empty() ? 0.0f : *std::max_element(image.dn.begin(), image.dn.end());
  const float w = max_dn > 0.0f ? std::min(white_dn, max_dn) : white_dn;
  std::vector<float> out(image.dn.size());
  for (std::size_t p = 0; p < out.size(); ++p) out[p] = std::pow(std::clamp(image.dn[p] / w, 0.0f, 1.0f), 1.0f / 2.2f);
  return out;
}

void WriteLaserImage(const std::string& stem, const LaserImage& image, float white_dn) {
  render::WriteExrLayers(stem + ".exr", image.width, image.height, {{"Y", image.dn.data()}});
  const std::vector<float> tone = DisplayTone(image, white_dn);
  render::WriteScaledImage(stem + ".png", image.width, image.height, 1, tone.data(), 1.0f);
}

}  // namespace seatwin::sensors::laser
