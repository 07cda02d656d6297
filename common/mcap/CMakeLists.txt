# MCAP files (https://mcap.dev/spec), written and read from the public specification: the
# recorder's export and recording format, and what Foxglove and the MCAP tools open. Pure C++ (no
# DDS). zstd and lz4 chunk compression from Debian's libzstd and liblz4, CRC-32 from zlib.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)
add_library(datethin_mcap STATIC src/writer.cpp src/reader.cpp src/compression.cpp)
target_include_directories(datethin_mcap PUBLIC include)
target_link_libraries(datethin_mcap PRIVATE PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB
  datethin::warnings)
add_library(datethin::mcap ALIAS datethin_mcap)
