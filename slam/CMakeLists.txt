# seatwin::slam — see README.md in this folder. Depends on the core (sim) and Eigen only.
seatwin_add_module(slam
  SOURCES
    dr_models.cpp
    dr_ekf.cpp
    boundary.cpp
    submap.cpp
    octree.cpp
    kdtree.cpp
    support_grid.cpp
    association.cpp
    plane_fit.cpp
    picp.cpp
    pose_slam.cpp
    usbl_aided.cpp
  PUBLIC_LIBS seatwin::sim Eigen3::Eigen)

# the pose-graph back end (slam/pose_graph.h): its own library so that seatwin::slam stays Ceres-free
find_package(Ceres REQUIRED)
seatwin_add_module(slam_graph
  SOURCES
    pose_graph.cpp
  PUBLIC_LIBS seatwin::slam
  PRIVATE_LIBS Ceres::ceres)
