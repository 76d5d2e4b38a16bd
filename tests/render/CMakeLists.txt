# tests for render
seatwin_add_test(render_embree_ray_scene_test
  SOURCES embree_ray_scene_test.cpp ../test_utils/analytic_meshes.cpp
  LIBS seatwin::render
  LABELS unit)
