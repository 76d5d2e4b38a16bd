# tests for the navigation sensors (DVL, AHRS, pressure/depth, USBL) against analytic ray scenes
seatwin_add_test(sensors_nav_test
  SOURCES dvl_test.cpp ahrs_test.cpp depth_test.cpp usbl_test.cpp gps_test.cpp
  LIBS seatwin::sensors LABELS unit)
