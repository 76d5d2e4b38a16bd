# tests of the scanner-arm calibration (manip/calib_sources.cmake), included by tests/manip/CMakeLists.txt
seatwin_add_test(manip_arm_calib_test
  SOURCES arm_calib_test.cpp
  LIBS seatwin::manip
  LABELS unit)
seatwin_add_test(manip_arm_calib_images_test
  SOURCES arm_calib_images_test.cpp
  LIBS seatwin::manip
  LABELS unit)
seatwin_add_test(manip_arm_calib_residual_test
  SOURCES arm_calib_residual_test.cpp
  LIBS seatwin::manip
  LABELS unit)
