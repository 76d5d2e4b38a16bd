seatwin_add_test(scenarios_test
  SOURCES
    scenario_test.cpp
    yaml_archive_test.cpp
    run_eval_test.cpp
    online_estimator_test.cpp
    scenario_validation_test.cpp
  LIBS seatwin::scenarios yaml-cpp)
