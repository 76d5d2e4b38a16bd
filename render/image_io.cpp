// The OpenEXR and OpenImageIO adapter of render/.
#include "render/image_io.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <OpenImageIO/imageio.h>

#include <exception>
#include <vector>

#include "sim/error.h"

namespace seatwin::render {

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
  try {
    Imf::Header header(w, h);
    Imf::FrameBuffer fb;
    const std::pair<const char*, const float*> layers[] = {
        {"Z", image.depth_m.data()}, {"N.X", nx.data()}, {"N.Y", ny.data()}, {"N.Z", nz.data()}, {"id", id.data()}};
    for (const auto& [name, data] : layers) {
      header.channels().insert(name, Imf::Channel(Imf::FLOAT));
      fb.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(data)), sizeof(float),
                                 sizeof(float) * static_cast<std::size_t>(w)));
    }
    Imf::OutputFile file(path.c_str(), header);
    file.setFrameBuffer(fb);
    file.writePixels(h);
  } catch (const std::exception& e) {
    throw sim::InputError(sim::FileLocation{path, 0, 0}, std::string("cannot write EXR: ") + e.what());
  }
}

void WritePreviewRgb(const std::string& path, const PreviewImage& image) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw sim::InputError(sim::FileLocation{path, 0, 0}, "no image writer for this file extension");
  const OIIO::ImageSpec spec(image.width_px, image.height_px, 3, OIIO::TypeDesc::UINT8);
  if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::UINT8, image.rgb.data()) || !out->close())
    throw sim::InputError(sim::FileLocation{path, 0, 0}, "cannot write image: " + out->geterror());
}

}  // namespace seatwin::render
