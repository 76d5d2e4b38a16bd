# tests for render
seatwin_add_test(render_embree_ray_scene_test
  SOURCES embree_ray_scene_test.cpp ../test_utils/analytic_meshes.cpp
  LIBS seatwin::render
  LABELS unit)
seatwin_add_test(render_preview_test
  SOURCES preview_test.cpp ../test_utils/analytic_meshes.cpp
  LIBS seatwin::render OpenEXR::OpenEXR PkgConfig::OIIO
  LABELS unit)
seatwin_add_test(render_ray_bench_test
  SOURCES ray_bench_test.cpp ../test_utils/analytic_meshes.cpp
  LIBS seatwin::render
  LABELS unit)
