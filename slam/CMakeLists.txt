# seatwin::slam — see README.md in this folder. Depends on the core (sim) and Eigen only.
seatwin_add_module(slam
  SOURCES
    dr_models.cpp
    dr_ekf.cpp
    boundary.cpp
    submap.cpp
    octree.cpp
  PUBLIC_LIBS seatwin::sim Eigen3::Eigen)
