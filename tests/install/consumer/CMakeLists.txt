# A project outside EdgeFlight that uses its message library, as a user would: find_package and
# EdgeFlight::msgs only (install_test builds it against the installed package).
cmake_minimum_required(VERSION 3.25)
project(edgeflight_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# install_test also asks for a version the package must refuse.
set(EF_CONSUMER_VERSION 0.1 CACHE STRING "the EdgeFlight version asked for")
find_package(EdgeFlight ${EF_CONSUMER_VERSION} REQUIRED)
message(STATUS "EdgeFlight ${EdgeFlight_VERSION} from ${EdgeFlight_DIR}, IDL in ${EdgeFlight_IDL_DIR}")

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE EdgeFlight::msgs)
