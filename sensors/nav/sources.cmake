# navigation sensors (DVL, AHRS, pressure/depth, USBL, surface GPS); paths relative to sensors/
set(SEATWIN_SENSORS_NAV_SOURCES
  nav/dvl.cpp
  nav/ahrs.cpp
  nav/depth.cpp
  nav/usbl.cpp
  nav/gps.cpp)
