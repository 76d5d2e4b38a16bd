# seatwin::mcap — just above sim/: an MCAP writer (and reader), ROS 2 CDR and message schemas, and the
# run-directory export / dataset import (docs/mcap.md). Includes sim/ and itself only (OpenImageIO reads the
# laser images' PNGs inside laser_images.cpp).
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
seatwin_add_module(mcap
  SOURCES
    crc32.cpp
    cdr.cpp
    writer.cpp
    ros2_messages.cpp
    run_readers.cpp
    export_topics.cpp
    laser_scans.cpp
    laser_images.cpp
    export.cpp
    reader.cpp
    import.cpp
  PUBLIC_LIBS seatwin::sim
  PRIVATE_LIBS PkgConfig::ZSTD PkgConfig::LZ4 PkgConfig::OIIO yaml-cpp)
