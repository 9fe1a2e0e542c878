cmake_minimum_required(VERSION 3.25)
project(edgeflight VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# The fuzz run (tests/fuzz) uses the tools built with AddressSanitizer and UndefinedBehaviorSanitizer
# in a tree of their own (target sanitized_tools); this switch makes such a tree.
option(EDGEFLIGHT_SANITIZE "build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(EDGEFLIGHT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(EdgeFlight)

enable_testing()

add_subdirectory(idl)
add_subdirectory(services)
add_subdirectory(hw_bridge)
add_subdirectory(edgeflow_service)
add_subdirectory(controller_service)
add_subdirectory(ground_station)
add_subdirectory(tests)

include(EdgeFlightPackage)
