#pragma once
/// @file
/// Writing preview layers to files: a multi-channel OpenEXR (float channels "Z" = depth_m, "N.X", "N.Y",
/// "N.Z" = normal_W, "id" = object id, −1 for none) and an 8-bit RGB image in any format OpenImageIO
/// writes (chosen by the extension: .png, .jpg, .tif, …). OpenEXR and OIIO stay inside image_io.cpp.

#include <string>

#include "render/preview.h"

namespace seatwin::render {

/// @throws sim::InputError naming the file when it cannot be written.
void WritePreviewExr(const std::string& path, const PreviewImage& image);

/// @throws sim::InputError naming the file when it cannot be written or the format is unknown.
void WritePreviewRgb(const std::string& path, const PreviewImage& image);

}  // namespace seatwin::render
