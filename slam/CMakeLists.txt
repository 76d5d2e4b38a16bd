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

# laser point-cloud SLAM (thesis Ch.5): coarse FPFH + RANSAC registration (the only PCL user, PCL's headers
# SYSTEM includes of slam/coarse_registration.cpp alone) and the scan-submap SLAM; its own library so that
# seatwin::slam stays PCL-free
# PCL found directly: its CMake package also finds VTK (and fails on VTK's MPI target), none of which is used
find_path(PCL_INCLUDE_DIR pcl/features/fpfh.h PATH_SUFFIXES pcl-1.13 REQUIRED)
foreach(c common kdtree search features filters)
  find_library(PCL_${c}_LIBRARY pcl_${c} REQUIRED)
  list(APPEND SEATWIN_PCL_LIBS ${PCL_${c}_LIBRARY})
endforeach()
find_library(LZ4_LIBRARY lz4 REQUIRED)  # FLANN's headers (KdTreeFLANN) use lz4
seatwin_add_module(slam_laser
  SOURCES
    coarse_registration.cpp
    laser_slam.cpp
  PUBLIC_LIBS seatwin::slam
  PRIVATE_LIBS ${SEATWIN_PCL_LIBS} ${LZ4_LIBRARY})
target_include_directories(seatwin_slam_laser SYSTEM PRIVATE ${PCL_INCLUDE_DIR})
