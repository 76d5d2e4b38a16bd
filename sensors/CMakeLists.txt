# seatwin::sensors — layer 3: sensor models (one pair per model). Uses sim, optics, scenes, render; never vehicle.
# Each sensor folder lists its sources (paths relative to this folder) in its sources.cmake.
include(${CMAKE_CURRENT_SOURCE_DIR}/laser/sources.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/mbes/sources.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/nav/sources.cmake)
seatwin_add_module(sensors
  SOURCES ${SEATWIN_SENSORS_LASER_SOURCES} ${SEATWIN_SENSORS_MBES_SOURCES} ${SEATWIN_SENSORS_NAV_SOURCES}
    sensor.cpp sensor_io.cpp  # the sensor seam (sensor.h)
  PUBLIC_LIBS seatwin::optics seatwin::render seatwin::scenes seatwin::sim
  PRIVATE_LIBS OpenEXR::OpenEXR PkgConfig::OIIO)
