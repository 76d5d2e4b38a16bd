# tests for manip (issue 21)
find_package(GTest REQUIRED)  # (imported targets are folder-scoped: this folder is added from the root)
seatwin_add_test(manip_kinematics_test
  SOURCES kinematics_test.cpp
  LIBS seatwin::manip
  LABELS unit)
seatwin_add_test(manip_occupancy_map_test
  SOURCES occupancy_map_test.cpp
  LIBS seatwin::manip
  LABELS unit)
find_package(ompl REQUIRED)
seatwin_add_test(manip_planner_test
  SOURCES planner_test.cpp
  LIBS seatwin::manip ${OMPL_LIBRARIES}
  LABELS unit)
target_include_directories(manip_planner_test SYSTEM PRIVATE ${OMPL_INCLUDE_DIR})
seatwin_add_test(manip_arm_scene_test
  SOURCES arm_scene_test.cpp
  LIBS seatwin::manip
  LABELS unit)
# the scanner-arm calibration's tests (issue 21, Ch.6 §4.2) list themselves in calib_tests.cmake
include(${CMAKE_CURRENT_SOURCE_DIR}/calib_tests.cmake)
seatwin_add_test(manip_episode_test
  SOURCES episode_test.cpp
  LIBS seatwin::manip
  LABELS unit)
seatwin_add_test(manip_episode_cost_test
  SOURCES episode_cost_test.cpp
  LIBS seatwin::manip
  LABELS unit)
seatwin_add_test(manip_observation_guard_test
  SOURCES observation_guard_test.cpp
  LIBS seatwin::manip
  LABELS unit)

# the manipulator scenario (issue 21) headless with its `expect:`, and byte-identical at 1 and 2 threads
set(manip_short manipulator_unknown_obstacles_short)
add_test(NAME scenario.${manip_short}
  COMMAND seatwin run ${PROJECT_SOURCE_DIR}/scenarios/reference/${manip_short}.yaml --quiet --threads 2 --overwrite
          --no-report --out ${CMAKE_BINARY_DIR}/scenario_runs/${manip_short}
          --junit ${CMAKE_BINARY_DIR}/scenario_runs/${manip_short}.junit.xml)
set_tests_properties(scenario.${manip_short} PROPERTIES LABELS "integration;manip" TIMEOUT 300
                     FIXTURES_SETUP manip_scenario_run)
set(manip_t1 ${CMAKE_BINARY_DIR}/scenario_runs/${manip_short}_t1)
add_test(NAME manip.scenario_determinism
  COMMAND bash -c "'$<TARGET_FILE:seatwin>' run '${PROJECT_SOURCE_DIR}/scenarios/reference/${manip_short}.yaml' --quiet --threads 1 --overwrite --no-report --out '${manip_t1}' && for f in metrics.json truth/ee_trajectory.csv truth/obstacles.csv est/map_occupied.csv manip/transits.csv scenario.resolved.yaml; do cmp '${manip_t1}/'$f '${CMAKE_BINARY_DIR}/scenario_runs/${manip_short}/'$f || exit 1; done")
set_tests_properties(manip.scenario_determinism PROPERTIES LABELS "integration;manip" TIMEOUT 300
                     FIXTURES_REQUIRED manip_scenario_run)
# unknown = occupied with the next-best-view exploration (docs/manipulation.md §7.5): its `expect:` (3 of 3, 0 collisions)
set(manip_occupied manipulator_unknown_obstacles_occupied)
add_test(NAME scenario.${manip_occupied}
  COMMAND seatwin run ${PROJECT_SOURCE_DIR}/scenarios/reference/${manip_occupied}.yaml --quiet --threads 2 --overwrite
          --no-report --out ${CMAKE_BINARY_DIR}/scenario_runs/${manip_occupied}
          --junit ${CMAKE_BINARY_DIR}/scenario_runs/${manip_occupied}.junit.xml)
set_tests_properties(scenario.${manip_occupied} PROPERTIES LABELS "integration;manip" TIMEOUT 400)
foreach(scenario manipulator_unknown_obstacles manipulator_unknown_obstacles_short manipulator_unknown_obstacles_occupied)
  add_test(NAME validate.${scenario} COMMAND seatwin validate ${PROJECT_SOURCE_DIR}/scenarios/reference/${scenario}.yaml)
  set_tests_properties(validate.${scenario} PROPERTIES LABELS "integration;manip" TIMEOUT 60)
endforeach()
