seatwin_add_test(sim_test
  SOURCES
    time_test.cpp
    pose_test.cpp
    rng_test.cpp
    diagnostics_test.cpp
    dataset_test.cpp
    gaussian_test.cpp
    byte_sink_test.cpp
    run_directory_test.cpp
    dataset_validation_test.cpp
    sensor_streams_test.cpp
    parallel_for_test.cpp
    csv_test.cpp
  LIBS seatwin::sim)
