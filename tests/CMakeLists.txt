# Multi-process tests, benchmarks and their helpers: none of it in a flight-only build
# (-DEDGEFLIGHT_BUILD_TESTS=OFF).
if(NOT EDGEFLIGHT_BUILD_TESTS)
  return()
endif()
add_subdirectory(support)
add_subdirectory(integration)
add_subdirectory(bench)
add_subdirectory(fuzz)
add_subdirectory(install)

# Layering of the tree (includes and CMake links: no upward arrow, no service using another) and
# link hygiene of the flight executables (no OpenCV / PNG / ground-station code in the services).
# Both are plain scripts anyone can run: cmake/check_layers.py, cmake/check_links.py BUILD_DIR.
add_test(NAME layering_test COMMAND ${PROJECT_SOURCE_DIR}/cmake/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME layering_selftest COMMAND ${PROJECT_SOURCE_DIR}/cmake/check_layers.py --self-test)
add_test(NAME link_hygiene_test COMMAND ${PROJECT_SOURCE_DIR}/cmake/check_links.py ${CMAKE_BINARY_DIR})
set_tests_properties(layering_test layering_selftest link_hygiene_test PROPERTIES LABELS unit)
