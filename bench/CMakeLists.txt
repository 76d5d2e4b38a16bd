# Benchmarks, built only with -DSEATWIN_BUILD_BENCH=ON (the root adds this folder under that option).
# One block per benchmark target; append new targets below with their own find_package calls, so that a
# missing optional dependency skips only its own target.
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

# --- scenarios: the map metrics of `seatwin eval` on a finished run's two maps, reference against fast
# (consistency and map-to-truth), timed in the same run. Run: ./bench/eval_maps /tmp/pkfull
add_executable(eval_maps eval_maps.cpp)
seatwin_set_target_defaults(eval_maps)
target_link_libraries(eval_maps PRIVATE seatwin::scenarios)
