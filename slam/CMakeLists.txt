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
