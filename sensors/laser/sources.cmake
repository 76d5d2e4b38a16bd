# Sources of the refracting laser-line scanner (sensors/laser/), relative to sensors/; included by
# sensors/CMakeLists.txt into the seatwin_sensors module.
set(SEATWIN_SENSORS_LASER_SOURCES
  laser/optics.cpp
  laser/flat_port.cpp
  laser/pinhole.cpp
  laser/refractive_camera.cpp
  laser/laser_projector.cpp
  laser/laser_scanner_config.cpp
  laser/sheet_surfaces.cpp
  laser/triangulation.cpp
  laser/laser_io.cpp
  laser/laser_image.cpp
  laser/laser_scan.cpp
)
