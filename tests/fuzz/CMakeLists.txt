# tests/fuzz (issue 25, docs/reliability.md): the hostile-input limits; the fuzz targets, replayed over their
# seed corpora and regression inputs in every build; with SEATWIN_FUZZ=ON (clang) the libFuzzer executables.
seatwin_add_test(fuzz_hostile_inputs_test SOURCES hostile_inputs_test.cpp
  LIBS seatwin::scenarios seatwin::scenes LABELS unit)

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
