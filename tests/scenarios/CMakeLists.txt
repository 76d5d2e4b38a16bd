seatwin_add_test(scenarios_test
  SOURCES
    scenario_test.cpp
    yaml_archive_test.cpp
    run_eval_test.cpp
    online_estimator_test.cpp
    scenario_validation_test.cpp
  LIBS seatwin::scenarios yaml-cpp)
# the laser scanner's belief in runs (scenarios/laser_records.h): `seatwin run` four times on a 2.3 s hold, one
# `seatwin slam`, five `seatwin validate`; the laser-calibrate file format through seatwin::studies
seatwin_add_test(laser_belief_test
  SOURCES laser_belief_test.cpp ../test_utils/cli.cpp
  LIBS seatwin::scenarios seatwin::studies
  LABELS integration)
add_dependencies(laser_belief_test seatwin)
