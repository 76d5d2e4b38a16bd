# Short CI variant of manipulator_unknown_obstacles (see its header): one cycle (three transits) instead of three, a
# 4 cm map. ~30 s of CPU (the scanner's ~2400 images and the FCL checks).
schema_version: 1
random_seed: 1
name: manipulator_unknown_obstacles_short
description: "Gantry + arm cycles its tool through three way-points around a box, a cup and a sphere it discovers with the laser scanner (short)."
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
  map: {resolution_m: 0.04, unknown: free, update_period_s: 0.5, padding_m: 0.05}
  scanner: {min_range_m: 0.6}
expect:
  # measured at seed 1 (this commit): 3 of 3 way-points (errors 9e-8 m, 4e-7 deg), 0 collisions, clearance 0.062 m,
  # 3 replans in the first transit, 23 in all, 3 recoveries; map 142855 voxels right / 1305 wrong / 203880 unknown.
  # Seeds 2-5 do NOT all hold (`--seed N`): 2: 2 of 3, 15 collision steps; 3: 3 of 3, 0, clearance 0.031 m;
  # 4: 2 of 3, 0; 5: 3 of 3, 16 collision steps (issue 21's target is every seed: the gap is open).
  # With the guarded motion of docs/manipulation.md §7.1 (`guard: {ahead_s: 1.0, margin_m: 0.0, max_unknown: 4,
  # max_hold_s: 2.0}`, scanner arm_margin_m 0.06), measured by hand (`--seed N`): seed 1: 1 of 3, 0 collisions;
  # 2: 2 of 3, 0; 3: 3 of 3, 0; 4: 2 of 3, 0; 5: 2 of 3, 0 (docs/manipulation.md §7.4). No collision at any seed,
  # but fewer way-points (transits end with no plan from where the arm holds): not on here until it holds 3 of 3.
  - {metric: manip.waypoints_reached, above: 2.5}
  - {metric: manip.collisions, below: 0.5}
  - {metric: manip.replans_first_transit, above: 0.5}
