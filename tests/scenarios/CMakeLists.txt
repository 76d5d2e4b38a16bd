seatwin_add_test(scenarios_test
  SOURCES
    scenario_test.cpp
    yaml_archive_test.cpp
    evaluation_test.cpp
    online_estimator_test.cpp
    scenario_validation_test.cpp
  LIBS seatwin::scenarios yaml-cpp)
seatwin_add_test(scenarios_consistency_test
  SOURCES
    consistency_test.cpp
  LIBS seatwin::scenarios)
