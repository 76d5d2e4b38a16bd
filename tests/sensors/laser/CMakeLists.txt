# tests of the refracting laser-line scanner's image model (sensors/laser/)
seatwin_add_test(laser_test
  SOURCES
    laser_image_test.cpp
    laser_band_test.cpp
    triangulation_covariance_test.cpp
  LIBS seatwin::sensors
  LABELS unit)
