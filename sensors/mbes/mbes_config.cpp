#include "sensors/mbes/mbes_config.h"

#include "sim/error.h"

namespace seatwin::sensors::mbes {
namespace {

void Expect(bool ok, const std::string& key, const std::string& expected, const std::string& found) {
  if (!ok) throw sim::InputError({}, key, expected, found);
}

}  // namespace

void MbesConfig::Validate(const std::string& p) const {
  Expect(mode == "level0" || mode == "physical", p + ".mode", "level0 | physical", mode);
  Expect(beam_spacing == "equiangular" || beam_spacing == "equidistant", p + ".beam_spacing",
         "equiangular | equidistant", beam_spacing);
  Expect(beam_pattern == "sinc2" || beam_pattern == "gaussian", p + ".beam_pattern", "sinc2 | gaussian", beam_pattern);
  Expect(detection == "amplitude" || detection == "phase" || detection == "blend", p + ".detection",
         "amplitude | phase | blend", detection);
  Expect(processing_profile == "constant" || processing_profile == "true_profile", p + ".processing_profile",
         "constant | true_profile", processing_profile);
  Expect(beam_count >= 1, p + ".beam_count", ">= 1", std::to_string(beam_count));
  Expect(subrays_across >= 1 && subrays_along >= 1, p + ".subrays_across", ">= 1 on both axes",
         std::to_string(subrays_across) + " x " + std::to_string(subrays_along));
  Expect(max_range_m > min_range_m, p + ".max_range_m", "> min_range_m", std::to_string(max_range_m));
  Expect(swath_deg >= 0.0 && swath_deg < 179.0, p + ".swath_deg", "in [0, 179)", std::to_string(swath_deg));
  Expect(bandwidth_hz > 0.0, p + ".bandwidth_hz", "> 0", std::to_string(bandwidth_hz));
  Expect(ping_rate_hz > 0.0, p + ".ping_rate_hz", "> 0", std::to_string(ping_rate_hz));
  sound_speed_profile.Validate(p + ".sound_speed_profile");
  pan_tilt.Validate(p + ".pan_tilt");
}

}  // namespace seatwin::sensors::mbes
