# Multi-process tests, benchmarks and their helpers: none of it in a flight-only build
# (-DEDGEFLIGHT_BUILD_TESTS=OFF).
if(NOT EDGEFLIGHT_BUILD_TESTS)
  return()
endif()
add_subdirectory(support)
add_subdirectory(integration)
add_subdirectory(bench)
