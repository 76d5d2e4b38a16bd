# the pose-based EKF SLAM (issue 8) and the USBL-aided navigation filter
target_sources(seatwin_slam PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/pose_slam.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/usbl_aided.cpp)
