# manipulator_unknown_obstacles_short with `map.unknown: occupied` (docs/manipulation.md §7.5): unknown space below
# the scanner's blind top (the optical centre's height less its minimum range, 0.82 m here) is read as occupied; the
# run begins with a 13-pose pan-and-tilt sweep, and a transit whose goal (or the way to it) is still unseen moves to
# a next-best viewpoint short of the goal with the tool lifted 0.3 m, looks along the corridor and plans again.
# One cycle, 4 cm map; ~35-50 s of CPU. CTest scenario.manipulator_unknown_obstacles_occupied.
schema_version: 1
random_seed: 1
name: manipulator_unknown_obstacles_occupied
description: "The short manipulator scenario with unknown space read as occupied: a pan-and-tilt sweep first, next-best-view exploration towards unseen goals."
manipulator:
  tank_size_m: [4.5, 3.5, 2.0]
  X_WB: {translation_m: [0.3, 0.35, 1.65], rpy_deg: [0.0, 0.0, 0.0]}
  obstacles:
    - {name: box, kind: box, size_m: [0.3, 0.3, 0.7], X_WO: {translation_m: [2.1, 1.1, 0.35]}}
    - {name: cup, kind: cup, size_m: [0.1, 0.1, 0.7], X_WO: {translation_m: [2.65, 1.9, 0.35]}}
    - {name: sphere, kind: sphere, size_m: [0.3, 0.3, 0.3], X_WO: {translation_m: [1.55, 1.8, 0.3]}}
  waypoints_m: [[1.0, 1.0, 0.55], [3.2, 1.2, 0.55], [2.1, 2.6, 0.55]]
  tool_rpy_deg: [180.0, 0.0, 0.0]
  cycles: 1
  map:
    resolution_m: 0.04
    unknown: occupied
    update_period_s: 0.5
    padding_m: 0.05
    sweep_pan_tilt_deg: [[0, 0], [0, 40], [0, -40], [90, 40], [90, -40], [0, 70], [0, -70], [90, 70], [90, -70],
                         [45, 55], [-45, 55], [135, 55], [-135, 55]]
    explorations: 3
    explore_lift_m: 0.3
  scanner: {min_range_m: 0.6, arm_margin_m: 0.06, near_min_peak_dn: 230}
  guard: {ahead_s: 1.0, margin_m: 0.0, max_unknown: 4, max_hold_s: 2.0}
expect:
  # Measured (this commit, `seatwin run scenarios/reference/manipulator_unknown_obstacles_occupied.yaml --seed N`;
  # way-points of 3 / collision steps / explorations / min clearance m):
  #   seed 1: 3 / 0 / 3 / 0.137      seed 2: 3 / 0 / 5 / 0.105
  #   seed 3: 1 / 0 / 7 / 0.122      seed 4: 3 / 0 / 4 / 0.231      seed 5: 3 / 0 / 3 / 0.176
  # (seed 3: transits 1, 2 end on invalid goals: open)
  # Before (the whole box below the scanner read as occupied, no exploration): 1 of 3 at seeds 1, 2.
  - {metric: manip.waypoints_reached, above: 2.5}
  - {metric: manip.waypoint_error_max_m, below: 0.005}
  - {metric: manip.waypoint_error_max_deg, below: 1.0}
  - {metric: manip.collisions, below: 0.5}
  - {metric: manip.explorations, above: 0.5}
