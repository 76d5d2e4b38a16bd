# Tests mirror the modules. seatwin_add_test(name SOURCES ... LIBS ... LABELS unit|integration).
find_package(GTest REQUIRED)
include(GoogleTest)

# SEATWIN_STRICT_TESTS=OFF (developers only, while files are in flight) skips a test whose sources are
# missing instead of failing the configure; CI always runs strict.
option(SEATWIN_STRICT_TESTS "Fail the configure when a test source is missing" ON)

function(seatwin_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT SEATWIN_STRICT_TESTS)
    foreach(src ${T_SOURCES})
      if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src})
        message(WARNING "skipping test ${name}: ${src} is missing")
        return()
      endif()
    endforeach()
  endif()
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
add_subdirectory(scenes)
add_subdirectory(render)
add_subdirectory(vehicle)
add_subdirectory(sensors)
add_subdirectory(scenarios)
add_subdirectory(integration)
add_subdirectory(bench)
add_subdirectory(studies)

# the layering check: lower modules never include higher ones; slam/ includes only sim/
add_test(NAME layering COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/check_layers.py ${PROJECT_SOURCE_DIR})
set_tests_properties(layering PROPERTIES LABELS unit)
