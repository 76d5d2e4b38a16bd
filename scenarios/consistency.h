#pragma once
/// @file
/// Forwarding header: moved to eval/consistency.h (seatwin::eval). Kept only for the includes not yet
/// moved (bench/eval_maps.cpp); delete it with them.

#include "eval/consistency.h"
#include "scenarios/evaluation.h"

namespace seatwin::scenarios {
using eval::EvaluateConsistencyFast;
}  // namespace seatwin::scenarios
