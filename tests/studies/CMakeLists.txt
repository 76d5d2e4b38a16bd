# Tests of the studies (studies/): the cone study's physics, the plotting path, and the study commands
# through `seatwin` (forwarded to seatwin-study).
seatwin_add_test(studies_test
  SOURCES cone_study_test.cpp plot_test.cpp
  LIBS seatwin::studies seatwin::sensors
  LABELS unit)
seatwin_add_test(studies_cli_test
  SOURCES studies_cli_test.cpp ../test_utils/cli.cpp
  LIBS seatwin::sim nlohmann_json::nlohmann_json
  LABELS integration)
add_dependencies(studies_cli_test seatwin seatwin-study)
# `seatwin laser-calibrate --quick` (a 960 × 600 camera, 48 images, rendered and calibrated twice): 45 s on a loaded
# machine (the render 23 s, each calibration 7 s)
seatwin_add_test(laser_calibrate_test
  SOURCES laser_calibrate_test.cpp ../test_utils/cli.cpp
  LIBS seatwin::studies seatwin::sensors seatwin::sim nlohmann_json::nlohmann_json
  LABELS integration)
add_dependencies(laser_calibrate_test seatwin seatwin-study)
# the accuracy experiments' measurements (exact prism, rendered noise-free prism and wall): cheap
seatwin_add_test(laser_accuracy_test
  SOURCES laser_accuracy_test.cpp
  LIBS seatwin::studies seatwin::sensors seatwin::sim
  LABELS unit)
# `laser-calibrate --scenario`: tank_pipe_laser_slam_short's 480 × 300 scanner, its quick set rendered and calibrated
# in-process, the estimate loaded as the scenario's description: 7–10 s on the loaded machine
seatwin_add_test(laser_calibrate_scenario_test
  SOURCES laser_calibrate_scenario_test.cpp ../test_utils/cli.cpp
  LIBS seatwin::studies seatwin::scenarios seatwin::sim nlohmann_json::nlohmann_json
  LABELS unit)
