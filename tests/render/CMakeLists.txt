# tests for render
seatwin_add_test(render_embree_ray_scene_test
  SOURCES embree_ray_scene_test.cpp ../test_utils/analytic_meshes.cpp
  LIBS seatwin::render seatwin::bench
  LABELS unit)
# Transitional (issue 16): the raw-Embree baselines moved to bench/embree_raw.h (namespace seatwin::bench).
# Until embree_ray_scene_test.cpp includes "bench/embree_raw.h" and names bench::RawHits, bench::RawIntersect
# and bench::RawKernelOf, a header generated in the build tree (not in the source tree, so the layering
# check is not involved) forwards the old include to the new one. Delete this block with that change.
if(TARGET render_embree_ray_scene_test)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/compat/render/embree_raw.h
    "#pragma once\n#include \"bench/embree_raw.h\"\nnamespace seatwin::render {\nusing bench::RawHits;\n"
    "using bench::RawIntersect;\nusing bench::RawKernel;\nusing bench::RawKernelOf;\n}\n")
  target_include_directories(render_embree_ray_scene_test PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/compat)
endif()
seatwin_add_test(render_preview_test
  SOURCES preview_test.cpp ../test_utils/analytic_meshes.cpp
  LIBS seatwin::render OpenEXR::OpenEXR PkgConfig::OIIO
  LABELS unit)
# the scene commands through the built executable (exit codes, the files they write)
seatwin_add_test(render_scene_cli_test
  SOURCES scene_cli_test.cpp ../test_utils/cli.cpp
  LIBS seatwin::scenes
  LABELS integration)
add_dependencies(render_scene_cli_test seatwin)
