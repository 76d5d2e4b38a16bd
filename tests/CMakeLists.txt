# Tests mirror the modules. seatwin_add_test(name SOURCES ... LIBS ... LABELS unit|integration).
find_package(GTest REQUIRED)
include(GoogleTest)

function(seatwin_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  seatwin_set_target_defaults(${name})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  # the module under test labels every test of its folder (tests/<module>/...): `ctest -L slam`
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
  string(REGEX REPLACE "/.*" "" module "${rel}")
  get_property(dir_labels DIRECTORY PROPERTY LABELS)
  if(NOT module IN_LIST dir_labels)
    set_property(DIRECTORY APPEND PROPERTY LABELS ${module})
  endif()
  # where the sources and the seatwin executable are (environment variables of the same names override)
  target_compile_definitions(${name} PRIVATE SEATWIN_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SEATWIN_TEST_BINARY="$<TARGET_FILE:seatwin>")
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(sim)
add_subdirectory(slam)
add_subdirectory(optics)
add_subdirectory(scenes)
add_subdirectory(render)
add_subdirectory(vehicle)
add_subdirectory(sensors)
add_subdirectory(eval)
add_subdirectory(scenarios)
add_subdirectory(integration)
add_subdirectory(bench)
add_subdirectory(studies)
add_subdirectory(sweeps)
add_subdirectory(fuzz)

# the layering check (tools/check_layers.py: which folder may include which) and the size check
# (tools/check_sizes.py: files <= 800 lines, functions <= 80 outside tests/), each with its own test
add_test(NAME layering COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME sizes COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/check_sizes.py ${PROJECT_SOURCE_DIR})
add_test(NAME sizes_selftest COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/tools/check_sizes_test.py)
# the house format: every tracked C++ file as clang-format-14 formats it with the root .clang-format
add_test(NAME format COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_format.sh ${PROJECT_SOURCE_DIR})
# the report's files are written whole or not at all (a failed re-render keeps the previous report), issue 25
add_test(NAME report_atomic COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/tools/report_atomic_test.py)
set_tests_properties(layering sizes sizes_selftest format report_atomic PROPERTIES LABELS unit)
