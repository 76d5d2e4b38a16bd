# tests for sensors: one folder per sensor family
foreach(family laser mbes nav)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${family}/CMakeLists.txt)
    add_subdirectory(${family})
  endif()
endforeach()
seatwin_add_test(sensor_test SOURCES sensor_test.cpp LIBS seatwin::sensors)  # the sensor seam (sensors/sensor.h)
