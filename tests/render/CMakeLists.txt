# tests for render
seatwin_add_test(render_embree_ray_scene_test
  SOURCES embree_ray_scene_test.cpp ../test_utils/analytic_meshes.cpp
  LIBS seatwin::render seatwin::bench
  LABELS unit)
seatwin_add_test(render_preview_test
  SOURCES preview_test.cpp ../test_utils/analytic_meshes.cpp
  LIBS seatwin::render OpenEXR::OpenEXR PkgConfig::OIIO
  LABELS unit)
# render/posed_scene: a static part and posed instances against a rebuilt static scene (issue 21)
seatwin_add_test(render_posed_scene_test
  SOURCES posed_scene_test.cpp ../test_utils/analytic_meshes.cpp
  LIBS seatwin::render
  LABELS unit)
# the scene commands through the built executable (exit codes, the files they write)
seatwin_add_test(render_scene_cli_test
  SOURCES scene_cli_test.cpp ../test_utils/cli.cpp
  LIBS seatwin::scenes
  LABELS integration)
add_dependencies(render_scene_cli_test seatwin)
