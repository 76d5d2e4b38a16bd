#include "mcap/laser_images.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>

#include "mcap/cdr.h"
#include "mcap/ros2_messages.h"
#include "sim/csv.h"
#include "sim/dataset.h"
#include "sim/error.h"

namespace seatwin::mcap {

Mono16Image ReadMono16Png(const std::filesystem::path& file) {
  auto in = OIIO::ImageInput::open(file.string());
  if (!in) throw sim::InputError(sim::FileLocation{file.string()}, "cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels != 1)
    throw sim::InputError(sim::FileLocation{file.string()}, "image channels", "1 (grey)",
                          std::to_string(spec.nchannels));
  Mono16Image out;
  out.width = spec.width;
  out.height = spec.height;
  out.value.resize(static_cast<std::size_t>(spec.width) * static_cast<std::size_t>(spec.height));
  // 8-bit values read as themselves (OIIO would rescale them into the 16-bit range)
  const bool eight = spec.format == OIIO::TypeDesc::UINT8;
  std::vector<std::uint8_t> bytes(eight ? out.value.size() : 0);
  const bool ok = eight ? in->read_image(0, 0, 0, 1, OIIO::TypeDesc::UINT8, bytes.data())
                        : in->read_image(0, 0, 0, 1, OIIO::TypeDesc::UINT16, out.value.data());
  if (!ok) throw sim::InputError(sim::FileLocation{file.string()}, "cannot read image: " + in->geterror());
  for (std::size_t i = 0; i < bytes.size(); ++i) out.value[i] = bytes[i];
  in->close();
  return out;
}

std::vector<LaserImageEntry> ReadLaserImageIndex(const std::filesystem::path& index_csv) {
  const std::string text = sim::ReadFile(index_csv);
  sim::CsvReader r(text, "t_s,image_index,scan_index,step,file", index_csv.string());
  std::vector<LaserImageEntry> out;
  while (r.NextRow()) {
    LaserImageEntry e;
    e.t_ns = r.Time();
    const long long image = r.Int(), scan = r.Int(), step = r.Int();
    if (image < 0 || scan < 0 || scan > 0xffffffffll) r.Refuse("a count ≥ 0", std::to_string(std::min(image, scan)));
    e.image_index = static_cast<std::uint64_t>(image);
    e.scan_index = static_cast<std::uint32_t>(scan);
    e.step = static_cast<std::int32_t>(step);
    e.file = std::string(r.Text());
    if (e.file.empty() || e.file.find('/') != std::string::npos || e.file.find('\\') != std::string::npos)
      r.Refuse("a file name in the index's folder", e.file);
    out.push_back(std::move(e));
  }
  return out;
}

std::string ImageMessage(const Mono16Image& image, sim::TimeNs t_ns, const std::string& frame) {
  CdrWriter w;
  ros2::Put(&w, ros2::Header{t_ns, frame});
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(image.height));
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(image.width));
  w.PutString("mono16");
  w.Put<std::uint8_t>(0);  // is_bigendian: the host's little-endian words as they are
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(2 * image.width));
  w.PutBytes(std::string_view(reinterpret_cast<const char*>(image.value.data()), 2 * image.value.size()));
  return w.Take();
}

}  // namespace seatwin::mcap
