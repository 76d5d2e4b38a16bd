// The OpenEXR and OpenImageIO adapter of render/.
#include "render/image_io.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <vector>

#include "sim/error.h"

namespace seatwin::render {
namespace {

// an image of `type` pixels through OIIO, the format chosen by the extension
void WriteTyped(const std::string& path, int w, int h, int channels, OIIO::TypeDesc type, const void* data) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw sim::InputError(sim::FileLocation{path, 0, 0}, "no image writer for this file extension");
  const OIIO::ImageSpec spec(w, h, channels, type);
  if (!out->open(path, spec) || !out->write_image(type, data) || !out->close())
    throw sim::InputError(sim::FileLocation{path, 0, 0}, "cannot write image: " + out->geterror());
}

}  // namespace

void WriteExrLayers(const std::string& path, int width, int height, const std::vector<ExrLayer>& layers) {
  try {
    Imf::Header header(width, height);
    Imf::FrameBuffer fb;
    for (const ExrLayer& layer : layers) {
      header.channels().insert(layer.name, Imf::Channel(Imf::FLOAT));
      fb.insert(layer.name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(layer.data)),
                                       sizeof(float), sizeof(float) * static_cast<std::size_t>(width)));
    }
    Imf::OutputFile file(path.c_str(), header);
    file.setFrameBuffer(fb);
    file.writePixels(height);
  } catch (const std::exception& e) {
    throw sim::InputError(sim::FileLocation{path, 0, 0}, std::string("cannot write EXR: ") + e.what());
  }
}

void WriteScaledImage(const std::string& path, int width, int height, int channels, const float* data, float white,
                      bool sixteen_bit) {
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
                        static_cast<std::size_t>(channels);
  const double top = sixteen_bit ? 65535.0 : 255.0;
  auto q = [&](float v) { return std::clamp(std::lround(v / white * top), 0l, static_cast<long>(top)); };
  if (sixteen_bit) {
    std::vector<std::uint16_t> buf(n);
    for (std::size_t i = 0; i < n; ++i) buf[i] = static_cast<std::uint16_t>(q(data[i]));
    WriteTyped(path, width, height, channels, OIIO::TypeDesc::UINT16, buf.data());
    return;
  }
  std::vector<std::uint8_t> buf(n);
  for (std::size_t i = 0; i < n; ++i) buf[i] = static_cast<std::uint8_t>(q(data[i]));
  WriteTyped(path, width, height, channels, OIIO::TypeDesc::UINT8, buf.data());
}

void WritePreviewExr(const std::string& path, const PreviewImage& image) {
  const int w = image.width_px, h = image.height_px;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  // planar float copies of the layers
  std::vector<float> nx(n), ny(n), nz(n), id(n);
  for (std::size_t i = 0; i < n; ++i) {
    nx[i] = image.normal_W[i].x();
    ny[i] = image.normal_W[i].y();
    nz[i] = image.normal_W[i].z();
    id[i] = static_cast<float>(image.object_id[i]);
  }
  WriteExrLayers(
      path, w, h,
      {{"Z", image.depth_m.data()}, {"N.X", nx.data()}, {"N.Y", ny.data()}, {"N.Z", nz.data()}, {"id", id.data()}});
}

void WritePreviewRgb(const std::string& path, const PreviewImage& image) {
  WriteTyped(path, image.width_px, image.height_px, 3, OIIO::TypeDesc::UINT8, image.rgb.data());
}

}  // namespace seatwin::render
