# tests for slam (fixtures: analytic seabed, simulated multibeam and navigation, in slam_fixtures.*)
seatwin_add_test(slam_test
  SOURCES
    slam_fixtures.cpp
    dr_models_test.cpp
    dr_ekf_test.cpp
    submap_test.cpp
    octree_test.cpp
    association_test.cpp
    picp_test.cpp
    submap_registration_test.cpp
    # the frozen references these tests compare with (tests/reference/README.md)
    ${PROJECT_SOURCE_DIR}/tests/reference/slam/submap_reference.cpp
    ${PROJECT_SOURCE_DIR}/tests/reference/slam/octree_reference.cpp
    ${PROJECT_SOURCE_DIR}/tests/reference/slam/association_reference.cpp
  LIBS seatwin::slam)

# the pose-based EKF SLAM and the USBL-aided navigation filter
seatwin_add_test(pose_slam_test
  SOURCES
    slam_fixtures.cpp
    pose_slam_fixtures.cpp
    pose_slam_test.cpp
    common_heading_test.cpp
    usbl_aided_test.cpp
  LIBS seatwin::slam)

# the pose-graph back end (Ceres)
seatwin_add_test(pose_graph_test
  SOURCES
    slam_fixtures.cpp
    pose_slam_fixtures.cpp
    pose_graph_test.cpp
  LIBS seatwin::slam_graph)

# laser point-cloud SLAM (thesis Ch.5): coarse FPFH + RANSAC registration, pICP on laser scans, scan submaps
# (fixtures: an analytic pipe-and-valve structure and a ray-cast laser scan, laser_scan_fixtures.*)
seatwin_add_test(laser_slam_test
  SOURCES
    laser_scan_fixtures.cpp
    coarse_registration_test.cpp
    laser_slam_test.cpp
    laser_registration_options_test.cpp
  LIBS seatwin::slam_laser)
# the scenario key slam.backend and the pose-graph back end inside a run (drives the seatwin executable)
seatwin_add_test(slam_backend_test
  SOURCES
    slam_backend_test.cpp
    ../test_utils/cli.cpp
  LIBS seatwin::scenarios
  LABELS integration)
add_dependencies(slam_backend_test seatwin)
