# tests of the scanner-arm calibration (manip/calib_sources.cmake), included by tests/manip/CMakeLists.txt
