#pragma once
/// @file
/// File output of the laser scanner's images, through the one image writer of seatwin (render/image_io):
/// the digital numbers as a float EXR (the physical values) and as an 8-bit PNG for a person to look at
/// (tone-mapped, below). The scan cloud is written by WriteScanPly (laser_scan.h) through sim/ply; the study
/// figures are drawn by studies/plot_study.py.

#include <string>
#include <vector>

#include "sensors/laser/laser_image.h"

namespace seatwin::sensors::laser {

/// The display tone map of the PNG: t = (min(DN, w)/w)^(1/2.2), w = min(white_dn, the image's largest DN),
/// so the brightest stripe pixel is white and the ambient background (a few DN of 4095) stays visible
/// (≈ 40/255 for 6 DN under a 400-DN stripe; the linear [0, 4095] map gave at most 6/255). Values in [0, 1].
/// @pre white_dn > 0
std::vector<float> DisplayTone(const LaserImage& image, float white_dn);

/// Writes `image` as `<stem>.exr` (one float channel "Y", the DN) and `<stem>.png` (8-bit, DisplayTone).
/// @pre white_dn > 0
/// @throws sim::InputError naming the file when it cannot be written.
void WriteLaserImage(const std::string& stem, const LaserImage& image, float white_dn);

}  // namespace seatwin::sensors::laser
