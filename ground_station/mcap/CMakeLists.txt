# ef_mcap: MCAP writer (chunked, indexed, crash-safe), tolerant reader, info and recover.
find_package(ZLIB REQUIRED)
ef_library(ef_mcap
  SOURCES src/compression.cpp src/writer.cpp src/reader.cpp src/recover.cpp
  DEPS PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB)

ef_test(mcap_test
  SOURCES test/mcap_test.cpp
  DEPS ef_mcap
  LABELS unit)

# Interop with the official MCAP TypeScript reader and Foxglove's OMG-IDL/CDR decoders. Its source and
# the node tooling live in tests/interop/ (needs `npm ci` there; skipped with a reason otherwise).
ef_test(mcap_interop_test
  SOURCES ${PROJECT_SOURCE_DIR}/tests/interop/mcap_interop_test.cpp
  DEPS ef_mcap ef_introspection ef_msgs
  LABELS integration
  TIMEOUT 300
  DEFINITIONS EF_INTEROP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

ef_benchmark(mcap_bench
  SOURCES bench/mcap_bench.cpp
  DEPS ef_mcap ef_introspection)
