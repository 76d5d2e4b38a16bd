# seatwin::sensors — layer 3: sensor models (one pair per model). Uses sim, scenes, render; never vehicle.
set(SEATWIN_SENSORS_SOURCES sensors.cpp)
list(APPEND SEATWIN_SENSORS_SOURCES sensor.cpp sensor_io.cpp laser_stripes.cpp)  # the sensor seam (sensor.h)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/laser/sources.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/laser/sources.cmake)
  list(APPEND SEATWIN_SENSORS_SOURCES ${SEATWIN_SENSORS_LASER_SOURCES})
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mbes/sources.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/mbes/sources.cmake)
  list(APPEND SEATWIN_SENSORS_SOURCES ${SEATWIN_SENSORS_MBES_SOURCES})
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/nav/sources.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/nav/sources.cmake)
  list(APPEND SEATWIN_SENSORS_SOURCES ${SEATWIN_SENSORS_NAV_SOURCES})
endif()
seatwin_add_module(sensors
  SOURCES ${SEATWIN_SENSORS_SOURCES}
  PUBLIC_LIBS seatwin::render seatwin::scenes seatwin::sim
  PRIVATE_LIBS Ceres::ceres OpenEXR::OpenEXR PkgConfig::OIIO)
