# tests of the laser scanner's measurement model (optics/): refraction and flat ports, pinhole, triangulation
seatwin_add_test(optics_test
  SOURCES
    refraction_port_test.cpp
    triangulation_test.cpp
    cone_family_test.cpp
    calib_camera_viewport_test.cpp
    calib_laser_viewport_test.cpp
    calib_laser_in_air_test.cpp
    corner_phase_model_test.cpp
  LIBS seatwin::optics Ceres::ceres
  LABELS unit)
