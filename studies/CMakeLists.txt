# studies/: the studies of seatwin's sensor models (thesis figures, demo scans), out of the library and
# out of the main tool. See README.md in this folder.
#  - seatwin::studies (seatwin_studies): the pure study computations (cone_study) and the one plotting
#    path (plot.cpp runs plot_study.py with Debian's /usr/bin/python3 + matplotlib).
#  - seatwin-study: the study executable, built next to `seatwin` (build/tools/), which `seatwin
#    cone-study`, `seatwin laser-scan` and `seatwin mbes sigma-study` run.
seatwin_add_module(studies
  SOURCES cone_study.cpp plot.cpp laser_calibrate_render.cpp laser_calibrate_images.cpp laser_calibrate_json.cpp
    laser_calibrate_truth.cpp
  PUBLIC_LIBS seatwin::scenarios seatwin::sensors seatwin::render seatwin::scenes seatwin::sim
    nlohmann_json::nlohmann_json)
target_compile_definitions(seatwin_studies PRIVATE SEATWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(seatwin-study
  main.cpp
  cone_study_command.cpp
  sigma_study_command.cpp
  laser_scan_command.cpp
  laser_calibrate_command.cpp)
seatwin_set_target_defaults(seatwin-study)
target_compile_definitions(seatwin-study PRIVATE SEATWIN_VERSION="${PROJECT_VERSION}")
target_link_libraries(seatwin-study PRIVATE seatwin::studies seatwin::sensors seatwin::render seatwin::scenes
  seatwin::sim CLI11::CLI11 nlohmann_json::nlohmann_json)
# next to the seatwin executable: `seatwin cone-study` etc. exec the sibling file
set_target_properties(seatwin-study PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
# the accuracy experiments and the miscalibration study of `seatwin laser-calibrate` (issue 20)
target_sources(seatwin_studies PRIVATE laser_accuracy.cpp laser_accuracy_geometry.cpp laser_sensitivity.cpp)
