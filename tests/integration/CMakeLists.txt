# Integration tests drive the seatwin executable end to end.
seatwin_add_test(cli_test
  SOURCES
    cli_test.cpp
    determinism_test.cpp
    layering_test.cpp
    out_safety_test.cpp
    dataset_doc_test.cpp
    validate_test.cpp
    all_sensors_test.cpp
    laser_records_test.cpp
    laser_slam_config_test.cpp
    ../test_utils/cli.cpp
  LIBS seatwin::scenarios
  LABELS integration)
add_dependencies(cli_test seatwin)

# the short reference scenarios run headless with their `expect:` conditions, as a CI gate (JUnit per run)
foreach(scenario pockmarks_survey_short harbour_pantilt_short rock_orbits_short cliff_survey_short
                 lava_tongue_rollbias_short lava_tongue_control_short all_sensors_short tank_pipe_laser_slam_short)
  add_test(NAME scenario.${scenario}
    COMMAND seatwin run ${PROJECT_SOURCE_DIR}/scenarios/reference/${scenario}.yaml --quiet --threads 2 --overwrite
            --out ${CMAKE_BINARY_DIR}/scenario_runs/${scenario}
            --junit ${CMAKE_BINARY_DIR}/scenario_runs/${scenario}.junit.xml)
  set_tests_properties(scenario.${scenario} PROPERTIES LABELS integration TIMEOUT 900
                       FIXTURES_SETUP reference_scenario_runs)
endforeach()

# across code versions the short reference scenarios' headline metrics stay within 1 % of the committed table
# (tests/reference/README.md: the identity policy); the script itself is tested on planted changes
set(reference_required)
foreach(scenario pockmarks_survey_short harbour_pantilt_short rock_orbits_short cliff_survey_short
                 lava_tongue_rollbias_short lava_tongue_control_short)
  list(APPEND reference_required --scenario ${scenario})
endforeach()
add_test(NAME reference.metrics_table
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/reference/metrics_table.py check
          ${PROJECT_SOURCE_DIR}/tests/reference/metrics_table.json ${CMAKE_BINARY_DIR}/scenario_runs ${reference_required})
set_tests_properties(reference.metrics_table PROPERTIES LABELS integration FIXTURES_REQUIRED reference_scenario_runs)
add_test(NAME reference.metrics_table_selftest
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/reference/metrics_table_test.py)
set_tests_properties(reference.metrics_table_selftest PROPERTIES LABELS unit)

# every reference scenario (the full variants too, which CI does not run) loads and validates
foreach(scenario pockmarks_survey harbour_pantilt rock_orbits cliff_survey lava_tongue_rollbias lava_tongue_control
                 pockmarks_survey_short harbour_pantilt_short rock_orbits_short cliff_survey_short
                 lava_tongue_rollbias_short lava_tongue_control_short all_sensors_short
                 tank_pipe_laser_slam tank_pipe_laser_slam_short)
  add_test(NAME validate.${scenario}
    COMMAND seatwin validate ${PROJECT_SOURCE_DIR}/scenarios/reference/${scenario}.yaml)
  set_tests_properties(validate.${scenario} PROPERTIES LABELS integration TIMEOUT 60)
endforeach()
