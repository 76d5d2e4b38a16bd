#pragma once
/// @file
/// File output of the laser scanner's images, through the one image writer of seatwin (render/image_io):
/// the digital numbers as a float EXR and as an 8-bit PNG. The scan cloud is written by WriteScanPly
/// (laser_scan.h) through sim/ply; the study figures are drawn by studies/plot_study.py.

#include <string>

#include "sensors/laser/laser_image.h"

namespace seatwin::sensors::laser {

/// Writes `image` as `<stem>.exr` (one float channel "Y", the DN) and `<stem>.png` (8-bit, [0, white_dn]
/// mapped to the full range). @pre white_dn > 0
/// @throws sim::InputError naming the file when it cannot be written.
void WriteLaserImage(const std::string& stem, const LaserImage& image, float white_dn);

}  // namespace seatwin::sensors::laser
