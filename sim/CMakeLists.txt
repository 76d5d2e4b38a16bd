# seatwin::sim — layer 0, the core: time, pose algebra, Gaussians, randomness, diagnostics, errors, and the
# dataset records and their readers/writers (so slam/ can read a dataset without anything higher). Eigen only
# in public headers.
seatwin_add_module(sim
  SOURCES
    assert.cpp
    time.cpp
    pose.cpp
    rng.cpp
    diagnostics.cpp
    error.cpp
    config.cpp
    dataset.cpp
    run_directory.cpp
    ply.cpp
    input_limits.cpp
    byte_sink.cpp
    sensor_streams.cpp
    parallel_for.cpp
  PUBLIC_LIBS Eigen3::Eigen Threads::Threads
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
