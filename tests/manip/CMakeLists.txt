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
