#include "sim/config.h"

#include <numbers>

namespace seatwin::sim {

PoseVec PoseConfig::ToPoseVec() const {
  const double d2r = std::numbers::pi / 180.0;
  return MakePose(translation_m.x(), translation_m.y(), translation_m.z(), rpy_deg.x() * d2r, rpy_deg.y() * d2r,
                  rpy_deg.z() * d2r);
}

}  // namespace seatwin::sim
