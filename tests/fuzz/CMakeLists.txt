# tests/fuzz (issue 25, docs/reliability.md): the hostile-input limits; the fuzz targets, replayed over their
# seed corpora and regression inputs in every build; with SEATWIN_FUZZ=ON (clang) the libFuzzer executables.
seatwin_add_test(fuzz_hostile_inputs_test SOURCES hostile_inputs_test.cpp
  LIBS seatwin::scenarios seatwin::scenes seatwin::mcap LABELS unit)

# the write faults a FileSink injects (SEATWIN_FAULT_INJECT, sim/byte_sink.h)
seatwin_add_test(fuzz_sink_fault_test SOURCES sink_fault_test.cpp LIBS seatwin::sim LABELS unit)

set(fuzz_libs_scenario seatwin::scenarios)
set(fuzz_libs_gltf seatwin::scenes)
set(fuzz_libs_dataset seatwin::sim)
set(fuzz_libs_mcap seatwin::mcap)
foreach(t scenario gltf dataset mcap)
  # the replay of corpus/<t>/ and regressions/<t>/ (a unit test of every build)
  add_executable(fuzz_replay_${t} fuzz_${t}.cpp replay_main.cpp)
  seatwin_set_target_defaults(fuzz_replay_${t})
  target_link_libraries(fuzz_replay_${t} PRIVATE ${fuzz_libs_${t}})
  add_test(NAME fuzz.replay_${t} COMMAND fuzz_replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}
    ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
  set_tests_properties(fuzz.replay_${t} PROPERTIES LABELS "unit;fuzz")
  if(SEATWIN_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    seatwin_set_target_defaults(fuzz_${t})
    target_link_libraries(fuzz_${t} PRIVATE ${fuzz_libs_${t}})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()

# faults end to end (kill -9, full disk, unusable output parents) with the seatwin executable
seatwin_add_test(fuzz_fault_test SOURCES fault_test.cpp ../test_utils/cli.cpp LIBS seatwin::sim LABELS integration)
add_dependencies(fuzz_fault_test seatwin)

# TSan (SEATWIN_SANITIZE=thread): the run loop's worker pool with its own tests, three translation units
if(SEATWIN_SANITIZE MATCHES "thread")
  add_executable(tsan_worker_pool_test ${PROJECT_SOURCE_DIR}/tests/sim/parallel_for_test.cpp
    ${PROJECT_SOURCE_DIR}/sim/parallel_for.cpp ${PROJECT_SOURCE_DIR}/sim/assert.cpp)
  seatwin_set_target_defaults(tsan_worker_pool_test)
  target_link_libraries(tsan_worker_pool_test PRIVATE Threads::Threads Eigen3::Eigen GTest::gtest GTest::gtest_main)
endif()

# the CRC-32 of the MCAP reader without libFuzzer's coverage and at -O2 in a fuzz build: a loop without branches
# to learn from, which with the coverage hooks (and std::array's operator[] left out of line at -O1) took 35 % of
# fuzz_mcap's time; ASan still checks its reads
if(SEATWIN_FUZZ)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/mcap/crc32.cpp DIRECTORY ${PROJECT_SOURCE_DIR}/mcap
    PROPERTIES COMPILE_OPTIONS "-fno-sanitize=fuzzer-no-link;-O2")
endif()
