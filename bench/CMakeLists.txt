# bench/: all performance code of seatwin, out of the product.
#  - seatwin::bench (seatwin_bench): the raw-Embree baselines (embree_raw.cpp, with render/ the only rtc*
#    code) and the ray-throughput workloads (ray_bench.cpp); tests may link it.
#  - seatwin-bench: the benchmark executable, built by the default configuration next to `seatwin`
#    (build/tools/), which `seatwin bench X …` runs. See README.md in this folder.
#  - with -DSEATWIN_BUILD_BENCH=ON only: the Google Benchmark / Open3D comparison targets below.
seatwin_add_module(bench
  SOURCES embree_raw.cpp ray_bench.cpp
  PUBLIC_LIBS seatwin::render seatwin::scenes seatwin::sim
  PRIVATE_LIBS embree Threads::Threads)

add_executable(seatwin-bench
  main.cpp
  rays.cpp
  mbes.cpp
  mbes_survey.cpp
  laser.cpp
  picp.cpp
  picp_real.cpp
  vehicle.cpp)
seatwin_set_target_defaults(seatwin-bench)
target_compile_definitions(seatwin-bench PRIVATE SEATWIN_VERSION="${PROJECT_VERSION}")
target_link_libraries(seatwin-bench PRIVATE seatwin::bench seatwin::scenarios seatwin::slam seatwin::sensors
  seatwin::vehicle seatwin::render seatwin::scenes seatwin::sim CLI11::CLI11 nlohmann_json::nlohmann_json
  Threads::Threads)
# next to the seatwin executable: `seatwin bench` execs the sibling file
set_target_properties(seatwin-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)

# the manipulator Monte Carlo (issue 21; bench/manip_mc.cpp), not in CI: ./tools/seatwin-manip-mc --help
add_executable(seatwin-manip-mc manip_mc.cpp)
seatwin_set_target_defaults(seatwin-manip-mc)
target_compile_definitions(seatwin-manip-mc PRIVATE SEATWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(seatwin-manip-mc PRIVATE seatwin::scenarios seatwin::manip seatwin::sensors CLI11::CLI11)
set_target_properties(seatwin-manip-mc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)

if(NOT SEATWIN_BUILD_BENCH)
  return()
endif()
# Benchmark-only dependencies. One block per target with its own find_package calls, so that a missing
# optional dependency skips only its own target.
find_package(benchmark REQUIRED)

# --- slam: pICP against Open3D point-to-plane ICP and GICP on the same pairs (Open3D is a
# benchmark-only dependency: Debian libopen3d-dev). Run: ./bench/picp_open3d
find_package(Open3D QUIET)
if(Open3D_FOUND)
  add_executable(picp_open3d picp_open3d.cpp)
  seatwin_set_target_defaults(picp_open3d)
  target_link_libraries(picp_open3d PRIVATE seatwin::slam Open3D::Open3D benchmark::benchmark)
else()
  message(STATUS "bench: Open3D not found, picp_open3d skipped")
endif()

# --- eval: the map metrics of `seatwin eval` on a finished run's two maps, reference against fast
# (consistency and map-to-truth), timed in the same run. Run: ./bench/eval_maps /tmp/pkfull
add_executable(eval_maps eval_maps.cpp)
seatwin_set_target_defaults(eval_maps)
target_link_libraries(eval_maps PRIVATE seatwin::scenarios)
