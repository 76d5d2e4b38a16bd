# tests of the pose-based EKF SLAM and the USBL-aided filter (issue 8)
seatwin_add_test(pose_slam_test
  SOURCES
    slam_fixtures.cpp
    pose_slam_fixtures.cpp
    pose_slam_test.cpp
    usbl_aided_test.cpp
  LIBS seatwin::slam)
