# seatwin: ray-traced underwater sensor simulator and digital twin.
# Root file: project, options, dependencies, modules in layer order (lower first).
cmake_minimum_required(VERSION 3.25)
project(seatwin VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(SEATWIN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SEATWIN_BUILD_BENCH "Also build the Google Benchmark / Open3D comparison targets of bench/ (make bench)" OFF)
option(SEATWIN_WERROR "Treat compiler warnings as errors" ON)

# sanitizers and fuzzing (issue 25, docs/reliability.md; clang): SEATWIN_SANITIZE=address,undefined or thread
# instruments every target; SEATWIN_FUZZ adds libFuzzer's coverage and the fuzz targets of tests/fuzz
set(SEATWIN_SANITIZE "" CACHE STRING "Sanitizers for every target (-fsanitize=...), e.g. address,undefined")
option(SEATWIN_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(SEATWIN_SANITIZE)
  add_compile_options(-fsanitize=${SEATWIN_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${SEATWIN_SANITIZE})
endif()
if(SEATWIN_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/tools/cmake)
include(SeatwinDefaults)
find_program(SEATWIN_CCACHE ccache)
if(SEATWIN_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${SEATWIN_CCACHE})
endif()

# dependencies: Debian 12 packages only (tools/install-deps.sh)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(embree 3 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(Threads REQUIRED)
find_package(Ceres REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d imgcodecs)  # optics/calib_camera_in_air.cpp only
find_package(Bullet REQUIRED CONFIGS BulletConfig-float64.cmake)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

# source revision baked into the binary (manifest.json), empty outside a git checkout
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  OUTPUT_VARIABLE SEATWIN_GIT_REV OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)

# modules, in layer order
add_subdirectory(sim)
add_subdirectory(mcap)
add_subdirectory(slam)
add_subdirectory(optics)
add_subdirectory(scenes)
add_subdirectory(render)
add_subdirectory(vehicle)
add_subdirectory(sensors)
add_subdirectory(eval)
add_subdirectory(manip)
add_subdirectory(scenarios)
add_subdirectory(bench)
add_subdirectory(studies)
add_subdirectory(sweeps)
add_subdirectory(tools)

if(SEATWIN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(tests/mcap)  # (seatwin_add_test is defined by tests/)
  add_subdirectory(tests/manip)
endif()
