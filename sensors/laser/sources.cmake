# Sources of the refracting laser-line scanner (sensors/laser/), relative to sensors/; included by
# sensors/CMakeLists.txt into the seatwin_sensors module. Its measurement model (ports, pinhole, projector,
# sheets, triangulation, the scanner description) is the optics/ module below; this folder renders images.
set(SEATWIN_SENSORS_LASER_SOURCES
  laser/laser_io.cpp
  laser/laser_band.cpp
  laser/laser_detect.cpp
  laser/laser_image.cpp
  laser/laser_scan.cpp
  laser/laser_stripes.cpp  # the laser as a vehicle sensor
  laser/calib_images.cpp  # passive images of chessboard targets (calibration)
  laser/calib_stripes.cpp  # stripe pixels of a calibration image, off-stripe rows removed
)
