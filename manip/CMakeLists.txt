# seatwin::manip — the manipulation twin (issue 21; docs/manipulation.md): the 8-DoF gantry + arm and the scanner's
# pan-and-tilt read from URDF (urdfdom) into KDL chains, the occupancy map (OctoMap), collision checks (FCL) and
# joint-space planning (OMPL RRT-Connect). Layer: above sim, scenes, render, optics and sensors (the laser scanner in
# the loop); nothing below includes it. The scanner–arm calibration (§4.2) lists its sources in calib_sources.cmake.
include(${CMAKE_CURRENT_SOURCE_DIR}/calib_sources.cmake)
find_package(orocos_kdl REQUIRED)
find_package(fcl REQUIRED)
find_package(ompl REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
pkg_check_modules(OCTOMAP REQUIRED IMPORTED_TARGET octomap)

seatwin_add_module(manip
  SOURCES
    urdf_chain.cpp
    kinematics.cpp
    occupancy_map.cpp
    collision.cpp
    planner.cpp
    trajectory.cpp
    arm_scene.cpp
    posed_ray_scene.cpp
    scanner_loop.cpp
    episode.cpp
    observation_guard.cpp
    episode_world.cpp
    ${SEATWIN_MANIP_CALIB_SOURCES}
  PUBLIC_LIBS seatwin::sensors seatwin::render seatwin::scenes seatwin::sim Eigen3::Eigen ${orocos_kdl_LIBRARIES} PkgConfig::OCTOMAP
  PRIVATE_LIBS PkgConfig::URDFDOM fcl ${OMPL_LIBRARIES} Ceres::ceres)  # Ceres: the scanner-arm calibration's NLLS
# OMPL's include folder only (its pkg-config flags force -std=c++14)
target_include_directories(seatwin_manip SYSTEM PRIVATE ${OMPL_INCLUDE_DIR})
target_compile_definitions(seatwin_manip PRIVATE SEATWIN_MANIP_MODEL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")
