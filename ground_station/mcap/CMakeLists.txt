# ef_mcap: MCAP writer (chunked, indexed, crash-safe), tolerant reader, info and recover.
find_package(ZLIB REQUIRED)
ef_library(ef_mcap
  SOURCES src/compression.cpp src/writer.cpp src/reader.cpp src/recover.cpp
  DEPS PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB)

ef_test(mcap_test
  SOURCES test/mcap_test.cpp
  DEPS ef_mcap
  LABELS unit)
