#include "sim/rng.h"

#include <cmath>
#include <numbers>

namespace seatwin::sim {

double Rng::Normal() {
  // Box–Muller with u1 in (0,1] so log(u1) is finite
  const double u1 = UniformOpen0();
  const double u2 = Uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace seatwin::sim
