# tests of the refracting laser-line scanner (sensors/laser/)
seatwin_add_test(laser_test
  SOURCES
    optics_test.cpp
    triangulation_test.cpp
    laser_image_test.cpp
  LIBS seatwin::sensors Ceres::ceres
  LABELS unit)
