#pragma once
/// @file
/// Forwarding header: moved to eval/map_distance.h (seatwin::eval). Kept only for the includes not yet
/// moved (bench/eval_maps.cpp); delete it with them.

#include "eval/map_distance.h"

namespace seatwin::scenarios {
using eval::kMapToTruthFar_m;
using eval::kMapToTruthNear_m;
using eval::MapToTruthDistances;
}  // namespace seatwin::scenarios
