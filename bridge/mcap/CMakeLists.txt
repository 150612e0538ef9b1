# milepost_mcap: MCAP (format "0") records, writer, streaming and indexed readers, recovery;
# milepost-mcap: the command-line tool over it (info, cat, filter, recover).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(MILEPOST_ZSTD IMPORTED_TARGET libzstd)
  pkg_check_modules(MILEPOST_LZ4 IMPORTED_TARGET liblz4)
endif()
if(TARGET PkgConfig::MILEPOST_ZSTD AND TARGET PkgConfig::MILEPOST_LZ4)
  set(MILEPOST_MCAP_COMPRESSION_LIBS PkgConfig::MILEPOST_ZSTD PkgConfig::MILEPOST_LZ4)
else()
  find_library(MILEPOST_ZSTD_LIBRARY zstd REQUIRED)
  find_library(MILEPOST_LZ4_LIBRARY lz4 REQUIRED)
  set(MILEPOST_MCAP_COMPRESSION_LIBS ${MILEPOST_ZSTD_LIBRARY} ${MILEPOST_LZ4_LIBRARY})
endif()

add_library(milepost_mcap STATIC
  src/byte_source.cpp
  src/codec.cpp
  src/compression.cpp
  src/crc32.cpp
  src/indexed_reader.cpp
  src/recover.cpp
  src/stream_reader.cpp
  src/writer.cpp)
target_include_directories(milepost_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(milepost_mcap PRIVATE ${MILEPOST_MCAP_COMPRESSION_LIBS})
milepost_warnings(milepost_mcap)

add_executable(milepost-mcap tools/mcap_main.cpp)
target_link_libraries(milepost-mcap PRIVATE milepost_mcap milepost_core)
milepost_warnings(milepost-mcap)
