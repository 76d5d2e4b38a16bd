# seatwin::scenes — the immutable world: meshes, materials, procedural generators, glTF in/out.
# See README.md in this folder. tinygltf stays private (gltf_io.cpp only).
seatwin_add_module(scenes
  SOURCES
    mesh_builders.cpp
    noise.cpp
    scene_utils.cpp
    seabed.cpp
    harbour.cpp
    pipes.cpp
    tank.cpp
    world_config.cpp
    gltf_io.cpp
    calib_target.cpp
    triangle_grid.cpp
  PUBLIC_LIBS seatwin::sim Eigen3::Eigen
  PRIVATE_LIBS TinyGLTF::TinyGLTF)
