#include "sensors/laser/laser_io.h"

#include "render/image_io.h"

namespace seatwin::sensors::laser {

void WriteLaserImage(const std::string& stem, const LaserImage& image, float white_dn) {
  render::WriteExrLayers(stem + ".exr", image.width, image.height, {{"Y", image.dn.data()}});
  render::WriteScaledImage(stem + ".png", image.width, image.height, 1, image.dn.data(), white_dn);
}

}  // namespace seatwin::sensors::laser
