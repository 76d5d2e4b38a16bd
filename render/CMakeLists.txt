# seatwin::render — ray queries over a committed scene (Embree 3, private), the preview camera and image
# output. See README.md in this folder.
seatwin_add_module(render
  SOURCES
    embree_ray_scene.cpp
    posed_scene.cpp
    preview.cpp
    image_io.cpp
  PUBLIC_LIBS seatwin::scenes seatwin::sim Eigen3::Eigen
  PRIVATE_LIBS embree OpenEXR::OpenEXR PkgConfig::OIIO)
# no errno from sqrt (the hit normal's argument is never negative): the square root is one instruction
target_compile_options(seatwin_render PRIVATE -fno-math-errno)
