# The manipulation experiment of the thesis (Palomer Ch.6 §3.2, §5.2; Ch.7 §7.2.3, Figs 4, 13, 14) as a headless run:
# an 8-DoF manipulator (the 3.85 x 2.77 m Cartesian gantry + a 6-DoF arm of ~1 m reach, manip/models/gantry_arm.urdf)
# in an OSL-like tank cycles its tool through three way-points, the attitude the same (tool pointing down) at every
# one, three cycles (nine transits). Between each pair of way-points stands an obstacle the arm does not know: a box
# (A-B), a cup (B-C), a sphere (C-A), each taller than the way-points' tool height, so the direct motion hits it.
# The laser scanner on the pan-and-tilt on the gantry head scans while the arm moves (the vehicle scanner's camera
# binned 4 x 4, 56 mirror steps at 50 Hz: 1.1 s a scan), its pan-and-tilt aimed 0.6 m ahead of the tool towards the
# goal; every image's points (the arm's own removed by its model, nearer than 0.6 m dropped) go into a 2 cm OctoMap
# as rays from the optical centre. RRT-Connect plans in joint space with unknown space free (the thesis); every
# 0.5 s the rest of the path is re-checked against the map and, on a conflict, aborted and replanned.
# W: the tank, z up, floor z = 0, inner walls at x = 0 / 4.5 m, y = 0 / 3.5 m; the gantry's head 1.65 m above the floor.
schema_version: 1
random_seed: 1
name: manipulator_unknown_obstacles
description: "Gantry + arm cycles its tool three times through three way-points around a box, a cup and a sphere it discovers with the laser scanner."
manipulator:
  tank_size_m: [4.5, 3.5, 2.0]
  X_WB: {translation_m: [0.3, 0.35, 1.65], rpy_deg: [0.0, 0.0, 0.0]}
  obstacles:
    - {name: box, kind: box, size_m: [0.3, 0.3, 0.7], X_WO: {translation_m: [2.1, 1.1, 0.35]}}
    - {name: cup, kind: cup, size_m: [0.1, 0.1, 0.7], X_WO: {translation_m: [2.65, 1.9, 0.35]}}
    - {name: sphere, kind: sphere, size_m: [0.3, 0.3, 0.3], X_WO: {translation_m: [1.55, 1.8, 0.3]}}
  waypoints_m: [[1.0, 1.0, 0.55], [3.2, 1.2, 0.55], [2.1, 2.6, 0.55]]
  tool_rpy_deg: [180.0, 0.0, 0.0]
  cycles: 3
  map: {resolution_m: 0.02, unknown: free, update_period_s: 0.5, padding_m: 0.05}
  scanner: {min_range_m: 0.6, arm_margin_m: 0.06, near_min_peak_dn: 230}
  guard: {ahead_s: 1.0, margin_m: 0.0, max_unknown: 32, max_hold_s: 2.0}
expect:
  # the issue's acceptance targets. Guarded motion on (docs/manipulation.md §7.1) with `max_unknown: 32` (the volume
  # of the short scenario's 4 voxels at 4 cm) and the light curtain's dim near peaks dropped (§7.4), as the short
  # scenario. Measured (this commit, `seatwin run … --seed N --threads 2`, nice 10 on the loaded machine; way-points of
  # 9 / collision steps / replans in the first transit, in all / min clearance m / holds, of them timed out / voxels
  # presumed / recoveries / CPU s):
  #   seed 1: 9 / 0 / 1, 9 / 0.072 / 9, 3 / 133 / 1 / 192      seed 2: 9 / 0 / 1, 6 / 0.066 / 4, 2 / 99 / 1 / 205
  #   seed 3: 9 / 0 / 2, 8 / 0.055 / 10, 3 / 117 / 0 / 213     seed 4: 9 / 0 / 1, 7 / 0.076 / 4, 1 / 78 / 0 / 155
  #   seed 5: 9 / 0 / 4, 17 / 0.074 / 29, 11 / 529 / 0 / 277
  # way-point errors 9e-8 m, 4e-7 deg at every seed; map at seed 1: 850375 right / 5625 wrong / 1888544 unknown.
  # Before (guard off, no curtain filter, seed 1): 7 of 9 (transits 8, 9 ended short: no plan after 3 retreats),
  # 0 collisions, clearance 0.0074 m, 2 replans in the first transit, 26 in all, 8 recoveries; map 1118780 right /
  # 9047 wrong / 1616717 unknown.
  - {metric: manip.waypoints_reached, above: 8.5}
  - {metric: manip.waypoint_error_max_m, below: 0.005}
  - {metric: manip.waypoint_error_max_deg, below: 1.0}
  - {metric: manip.collisions, below: 0.5}
  - {metric: manip.replans_first_transit, above: 0.5}
  - {metric: manip.holds, above: 0.5}
