# tests/mcap: the MCAP writer, CDR and the export, checked by our own unit tests and by the reference clients
# from npm (@mcap/core, @foxglove/rosmsg2-serialization, …: package.json / package-lock.json here), installed
# by the fixture mcap.npm_install into the build tree (never the source tree) with Debian's node and npm.
find_package(GTest REQUIRED)  # (imported targets are folder-scoped: this folder is added from the root)
seatwin_add_test(mcap_test
  SOURCES
    mcap_test.cpp
    export_test.cpp
    reader_test.cpp
    laser_gps_test.cpp
    laser_images_test.cpp
    ../test_utils/cli.cpp
  LIBS seatwin::mcap seatwin::scenarios
  LABELS unit)
add_dependencies(mcap_test seatwin)

set(node_dir ${CMAKE_CURRENT_BINARY_DIR}/node)
configure_file(package.json ${node_dir}/package.json COPYONLY)
configure_file(package-lock.json ${node_dir}/package-lock.json COPYONLY)
set(validate ${CMAKE_CURRENT_SOURCE_DIR}/validate_export.cjs)
set(node_env NODE_PATH=${node_dir}/node_modules)
set(run_dir ${CMAKE_CURRENT_BINARY_DIR}/harbour_run)
set(bag_dir ${CMAKE_CURRENT_BINARY_DIR}/bags)
file(MAKE_DIRECTORY ${bag_dir})

add_test(NAME mcap.npm_install
  COMMAND npm ci --no-audit --no-fund --loglevel=error --prefix ${node_dir})
set_tests_properties(mcap.npm_install PROPERTIES FIXTURES_SETUP mcap_npm TIMEOUT 300 LABELS integration)

# one short run with --mcap (its run.mcap is validated too), exported again per compression below
add_test(NAME mcap.run
  COMMAND seatwin run ${PROJECT_SOURCE_DIR}/scenarios/reference/harbour_pantilt_short.yaml --quiet --threads 2
          --overwrite --mcap --no-report --out ${run_dir})
set_tests_properties(mcap.run PROPERTIES FIXTURES_SETUP mcap_run TIMEOUT 300 LABELS integration)

# a second run with every sensor (GPS fixes and dropouts, a manifest with warnings), exported with zstd
set(all_dir ${CMAKE_CURRENT_BINARY_DIR}/all_sensors_run)
add_test(NAME mcap.run_all_sensors
  COMMAND bash -c "'$<TARGET_FILE:seatwin>' run '${PROJECT_SOURCE_DIR}/scenarios/reference/all_sensors_short.yaml' --quiet --threads 2 --overwrite --no-report --out '${all_dir}' && rm -f '${bag_dir}/all.mcap' '${bag_dir}/all.topics.yaml' && '$<TARGET_FILE:seatwin>' export mcap '${all_dir}' --out '${bag_dir}/all.mcap' --compression zstd")
set_tests_properties(mcap.run_all_sensors PROPERTIES FIXTURES_SETUP mcap_all TIMEOUT 300 LABELS integration)

# the run's zstd and lz4 exports (run.mcap, from `run --mcap`, is the uncompressed one): one validator process
# reads run.mcap in full against the run and the compressed bags record by record, their messages equal
add_test(NAME mcap.validate_exports
  COMMAND bash -c "rm -f '${bag_dir}'/zstd.* '${bag_dir}'/lz4.* && for c in zstd lz4; do '$<TARGET_FILE:seatwin>' export mcap '${run_dir}' --out '${bag_dir}/'$c.mcap --compression $c > /dev/null || exit 1; done && /usr/bin/node '${validate}' '${run_dir}' '${run_dir}/run.mcap' '${bag_dir}/zstd.mcap' '${bag_dir}/lz4.mcap'")
set_tests_properties(mcap.validate_exports PROPERTIES FIXTURES_REQUIRED "mcap_npm;mcap_run" FIXTURES_SETUP mcap_bags
                     ENVIRONMENT "${node_env}" TIMEOUT 120 LABELS integration)
add_test(NAME mcap.validate_all_sensors COMMAND /usr/bin/node ${validate} ${all_dir} ${bag_dir}/all.mcap)
set_tests_properties(mcap.validate_all_sensors PROPERTIES FIXTURES_REQUIRED "mcap_npm;mcap_all"
                     ENVIRONMENT "${node_env}" TIMEOUT 120 LABELS integration)
# a laser-only run with the camera's images (laser_run.yaml), exported by `run --mcap`: /laser/image validated
# against the PNGs and /laser/points against the run's own per-scan PLYs, and the bag imported back to a dataset on which `seatwin slam` re-triangulates the run's clouds
set(laser_dir ${CMAKE_CURRENT_BINARY_DIR}/laser_run)
add_test(NAME mcap.run_laser_images
  COMMAND seatwin run ${CMAKE_CURRENT_SOURCE_DIR}/laser_run.yaml --quiet --threads 2 --overwrite --mcap --no-report
          --out ${laser_dir})
set_tests_properties(mcap.run_laser_images PROPERTIES FIXTURES_SETUP mcap_laser TIMEOUT 300 LABELS integration)
add_test(NAME mcap.validate_laser_images COMMAND /usr/bin/node ${validate} ${laser_dir} ${laser_dir}/run.mcap)
set_tests_properties(mcap.validate_laser_images PROPERTIES FIXTURES_REQUIRED "mcap_npm;mcap_laser"
                     ENVIRONMENT "${node_env}" TIMEOUT 120 LABELS integration)
add_test(NAME mcap.laser_round_trip
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/laser_round_trip.sh $<TARGET_FILE:seatwin> ${laser_dir}
          ${CMAKE_CURRENT_BINARY_DIR}/laser_round_trip)
set_tests_properties(mcap.laser_round_trip PROPERTIES FIXTURES_REQUIRED mcap_laser TIMEOUT 300 LABELS integration)

# the validator itself: one flipped byte inside a chunk's records must fail it (a CRC the client checks)
add_test(NAME mcap.validator_catches_corruption
  COMMAND bash -c "python3 -c \"import sys; b=bytearray(open(sys.argv[1],'rb').read()); b[len(b)//2]^=0x40; open(sys.argv[2],'wb').write(b)\" '${run_dir}/run.mcap' '${bag_dir}/corrupt.mcap' && ! /usr/bin/node '${validate}' '${run_dir}' '${bag_dir}/corrupt.mcap'")
set_tests_properties(mcap.validator_catches_corruption PROPERTIES FIXTURES_REQUIRED "mcap_npm;mcap_run"
                     ENVIRONMENT "${node_env}" TIMEOUT 120 LABELS integration)

# the lz4 bag -> import -> seatwin slam: DR byte-identical, SLAM within 1 cm of `seatwin slam` on the run
# itself, which is the run's own est/ (tests/integration/cli_test.cpp, all_sensors_test.cpp check that)
add_test(NAME mcap.round_trip
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/round_trip.sh $<TARGET_FILE:seatwin> ${run_dir} ${bag_dir}/lz4.mcap
          ${CMAKE_CURRENT_BINARY_DIR}/round_trip)
set_tests_properties(mcap.round_trip PROPERTIES FIXTURES_REQUIRED "mcap_run;mcap_bags" TIMEOUT 300 LABELS integration)

# /gps export → import about a geodetic origin, round trip of gps.csv (within 1 µm)
add_test(NAME mcap.gps_round_trip
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gps_round_trip.sh $<TARGET_FILE:seatwin> ${all_dir}
          ${CMAKE_CURRENT_BINARY_DIR}/gps_round_trip)
set_tests_properties(mcap.gps_round_trip PROPERTIES FIXTURES_REQUIRED mcap_all TIMEOUT 120 LABELS integration)

# our reader on bags written by @mcap/core's writer: foreign topic names and frames, zstd and lz4 chunks
add_test(NAME mcap.foreign_bags
  COMMAND /usr/bin/node ${CMAKE_CURRENT_SOURCE_DIR}/foreign_bag_test.cjs $<TARGET_FILE:seatwin>
          ${CMAKE_CURRENT_SOURCE_DIR}/foreign_topics.yaml ${CMAKE_CURRENT_BINARY_DIR}/foreign)
set_tests_properties(mcap.foreign_bags PROPERTIES FIXTURES_REQUIRED mcap_npm ENVIRONMENT "${node_env}" TIMEOUT 120
                     LABELS integration)

# every topic and frame tools/foxglove/seatwin-layout.json names exists in an export (the multibeam run's or the
# laser run's)
add_test(NAME mcap.layout_topics
  COMMAND /usr/bin/node ${CMAKE_CURRENT_SOURCE_DIR}/layout_test.cjs ${PROJECT_SOURCE_DIR}/tools/foxglove/seatwin-layout.json
          ${run_dir}/run.mcap ${laser_dir}/run.mcap)
set_tests_properties(mcap.layout_topics PROPERTIES FIXTURES_REQUIRED "mcap_npm;mcap_run;mcap_laser"
                     ENVIRONMENT "${node_env}" TIMEOUT 120 LABELS integration)

# the export streams: exporting 3 copies of the run back to back takes no more memory than the run itself
add_test(NAME mcap.export_bounded_memory
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bounded_memory.py $<TARGET_FILE:seatwin> ${run_dir}
          ${CMAKE_CURRENT_BINARY_DIR}/bounded_memory)
set_tests_properties(mcap.export_bounded_memory PROPERTIES FIXTURES_REQUIRED mcap_run TIMEOUT 300 LABELS integration)
