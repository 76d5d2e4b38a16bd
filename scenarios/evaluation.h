#pragma once
/// @file
/// Forwarding header: the evaluation moved to the eval/ module (eval/evaluation.h, seatwin::eval). Kept only
/// for the includes not yet moved (bench/eval_maps.cpp); delete it with them.

#include "eval/evaluation.h"

namespace seatwin::scenarios {
using eval::ConsistencyMetrics;
using eval::ConsistencyOptions;
using eval::EvaluateConsistency;
using eval::EvaluateMapToTruth;
using eval::EvaluateTrajectory;
using eval::InterpolatePose;
using eval::MapToTruth;
using eval::TrajectoryErrors;
}  // namespace seatwin::scenarios
