#pragma once
/// @file
/// The manipulator scenario's run (issue 21): the episode of manip/episode.h from the scenario's `manipulator:`
/// section, its files and metrics (docs/scenarios.md "Manipulator scenarios"):
///   truth/ee_trajectory.csv   the true tool pose, joints and pan-and-tilt at every control step, clearance
///   truth/obstacles.csv       the true world's primitives
///   est/map_occupied.csv      the belief: the final OctoMap's occupied voxel centres
///   manip/transits.csv        per transit: way-point, reached, replans, errors, duration
/// Metrics: manip.* (waypoints_reached of cycles · n, waypoint_error_max_m / _deg, replans,
/// replans_first_transit, collisions, contacts, min_clearance_m, tool_path_length_m, joint_path_length,
/// plans, images, map_voxels_right / _wrong / _unknown, map_free_in_solid, map_occupied_in_free).

#include <map>
#include <string>
#include <vector>

#include "scenarios/scenario.h"
#include "sim/run_directory.h"

namespace seatwin::scenarios {

/// Runs the episode of `scenario.manipulator` and writes its files into `dir` (their names appended to
/// `streams`) and its metrics. @pre scenario.manipulator
/// @throws sim::InputError for a way-point out of reach (located at its key)
void RunManipulatorScenario(const Scenario& scenario, const sim::RunDirectory& dir, std::vector<std::string>* streams,
                            std::map<std::string, double>* metrics);

}  // namespace seatwin::scenarios
