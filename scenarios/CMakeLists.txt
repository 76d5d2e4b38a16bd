# seatwin::scenarios — layer 4: the scenario schema, strict YAML loading/saving (yaml-cpp, private), the run loop.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/default.yaml SEATWIN_DEFAULT_SCENARIO)
configure_file(embedded_default.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/embedded_default.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS default.yaml)
seatwin_add_module(scenarios
  SOURCES
    yaml_archive.cpp
    scenario.cpp
    preflight.cpp
    runner.cpp
    sensing.cpp
    estimators.cpp
    record_merge.cpp
    online_estimator.cpp
    run_eval.cpp
    laser_offline.cpp
    laser_records.cpp
    laser_dead_reckoning.cpp
    manip_run.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/embedded_default.cpp
  PUBLIC_LIBS seatwin::manip seatwin::eval seatwin::sensors seatwin::vehicle seatwin::slam seatwin::slam_graph seatwin::render seatwin::scenes seatwin::sim
  PRIVATE_LIBS seatwin::slam_laser yaml-cpp nlohmann_json::nlohmann_json)
