#pragma once
/// @file
/// Writing images to files, the one image writer of seatwin: float layers as OpenEXR, and 8/16-bit
/// images in any format OpenImageIO writes (chosen by the extension: .png, .jpg, .tif, …). The preview
/// writes a multi-channel OpenEXR (float channels "Z" = depth_m, "N.X", "N.Y", "N.Z" = normal_W, "id" =
/// object id, −1 for none) and an 8-bit RGB image; sensors write their own images through the generic
/// calls. OpenEXR and OIIO stay inside image_io.cpp.

#include <string>
#include <utility>
#include <vector>

#include "render/preview.h"

namespace seatwin::render {

/// One float channel of an EXR: its name and `width × height` values, row-major.
struct ExrLayer {
  std::string name;
  const float* data = nullptr;
};

/// Writes float channels as one OpenEXR file. @pre every layer has width × height values
/// @throws sim::InputError naming the file when it cannot be written.
void WriteExrLayers(const std::string& path, int width, int height, const std::vector<ExrLayer>& layers);

/// Writes a float image (`channels` interleaved per pixel, row-major), mapping [0, white] linearly to the
/// full 8-bit (or 16-bit) range, in the format of the extension. @pre white > 0
/// @throws sim::InputError naming the file when it cannot be written or the format is unknown.
void WriteScaledImage(const std::string& path, int width, int height, int channels, const float* data, float white,
                      bool sixteen_bit = false);

/// @throws sim::InputError naming the file when it cannot be written.
void WritePreviewExr(const std::string& path, const PreviewImage& image);

/// @throws sim::InputError naming the file when it cannot be written or the format is unknown.
void WritePreviewRgb(const std::string& path, const PreviewImage& image);

}  // namespace seatwin::render
