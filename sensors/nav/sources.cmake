# navigation sensors (DVL, AHRS, pressure/depth, USBL); paths relative to sensors/
set(SEATWIN_SENSORS_NAV_SOURCES
  nav/dvl.cpp
  nav/ahrs.cpp
  nav/depth.cpp
  nav/usbl.cpp)
