# Short CI variant of manipulator_unknown_obstacles (see its header): one cycle (three transits) instead of three, a
# 4 cm map. ~20 s of CPU (the scanner's ~2000 images and the FCL checks).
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
  scanner: {min_range_m: 0.6, arm_margin_m: 0.06, near_min_peak_dn: 230}
  guard: {ahead_s: 1.0, margin_m: 0.0, max_unknown: 4, max_hold_s: 2.0}
expect:
  # Guarded motion on (docs/manipulation.md §7.1) and the light curtain's dim near peaks dropped (§7.4: below
  # 230 DN nearer than 1 m; before, they mapped ~70 phantom voxels in open water at seed 1, whose padded conflicts
  # left the arm with no valid start or goal). Measured (this commit, `--seed N`; way-points of 3 / collision steps /
  # replans in the first transit / min clearance m / holds, of them timed out / voxels presumed):
  #   seed 1: 3 / 0 / 1 / 0.117 / 8, 3 / 35      seed 2: 3 / 0 / 3 / 0.077 / 5, 2 / 12
  #   seed 3: 3 / 0 / 1 / 0.116 / 7, 2 / 12      seed 4: 3 / 0 / 1 / 0.105 / 5, 1 / 5
  #   seed 5: 3 / 0 / 5 / 0.102 / 11, 2 / 11
  # way-point errors 9e-8 m, 4e-7 deg at every seed. Before (guard off, no curtain filter): seeds 2 and 5 collided
  # (15, 16 steps), 2 and 4 reached 2 of 3; guard on without the filter: 1, 2, 3, 2, 2 of 3.
  - {metric: manip.waypoints_reached, above: 2.5}
  - {metric: manip.waypoint_error_max_m, below: 0.005}
  - {metric: manip.waypoint_error_max_deg, below: 1.0}
  - {metric: manip.collisions, below: 0.5}
  - {metric: manip.replans_first_transit, above: 0.5}
  - {metric: manip.holds, above: 0.5}
