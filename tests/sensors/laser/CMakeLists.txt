# tests of the refracting laser-line scanner's image model (sensors/laser/)
seatwin_add_test(laser_test
  SOURCES
    laser_image_test.cpp
    laser_band_test.cpp
    triangulation_covariance_test.cpp
    laser_scan_cloud_test.cpp
  LIBS seatwin::sensors
  LABELS unit)
# calibration from rendered images: chessboard scene objects, OpenCV corners, step 1 (calibrateCamera)
seatwin_add_test(laser_calib_test
  SOURCES
    calib_images_test.cpp
  LIBS seatwin::sensors
  LABELS unit)
