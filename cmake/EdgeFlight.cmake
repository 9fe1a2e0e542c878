# Small helpers that keep every folder's CMakeLists.txt to a few lines.
# Every target gets the same warnings; sources are always listed explicitly.

include(GNUInstallDirs)

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)

# Tests and benchmarks are optional: a flight-only build (-DEDGEFLIGHT_BUILD_TESTS=OFF) needs
# neither GoogleTest nor Google Benchmark nor OpenCV.
option(EDGEFLIGHT_BUILD_TESTS "Build unit/integration tests and benchmarks (GoogleTest, Google Benchmark)" ON)
# The OpenCV optical-flow baselines (Lucas-Kanade, DIS) for `efctl eval` and edgeflow_bench;
# no service needs them. Built when this is ON and OpenCV is found.
option(EDGEFLIGHT_BUILD_BASELINES "Build the OpenCV baselines (ef_baselines) if OpenCV is found" ${EDGEFLIGHT_BUILD_TESTS})
if(EDGEFLIGHT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
endif()
set(EF_HAVE_BASELINES OFF)
if(EDGEFLIGHT_BUILD_BASELINES)
  find_package(OpenCV QUIET COMPONENTS core imgproc video)
  if(OpenCV_FOUND)
    set(EF_HAVE_BASELINES ON)
    message(STATUS "OpenCV ${OpenCV_VERSION} found: baselines (ef_baselines) enabled")
  else()
    message(STATUS "OpenCV not found: baselines disabled (./edgeflight setup --with-baselines)")
  endif()
else()
  message(STATUS "EDGEFLIGHT_BUILD_BASELINES=OFF: no OpenCV baselines")
endif()

set(EF_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

# ef_library(NAME SOURCES ... [INCLUDE dir] [DEPS ...] [PUBLIC_DEPS ...] [TEST_ONLY])
# TEST_ONLY: a helper of tests and benchmarks, not built with EDGEFLIGHT_BUILD_TESTS=OFF.
function(ef_library name)
  cmake_parse_arguments(A "TEST_ONLY" "INCLUDE" "SOURCES;DEPS;PUBLIC_DEPS" ${ARGN})
  if(A_TEST_ONLY AND NOT EDGEFLIGHT_BUILD_TESTS)
    return()
  endif()
  add_library(${name} STATIC ${A_SOURCES})
  if(NOT A_INCLUDE)
    set(A_INCLUDE include)
  endif()
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/${A_INCLUDE})
  target_link_libraries(${name} PUBLIC ${A_PUBLIC_DEPS} PRIVATE ${A_DEPS})
  target_compile_options(${name} PRIVATE ${EF_WARNINGS})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# ef_executable(NAME SOURCES ... [DEPS ...] [TEST_ONLY])  -> build/bin/NAME
# A user tool: installed into bin/ (cmake --install, the .deb). TEST_ONLY: a stand-in process,
# driver or benchmark of the tests, never installed and not built with EDGEFLIGHT_BUILD_TESTS=OFF.
function(ef_executable name)
  cmake_parse_arguments(A "TEST_ONLY" "" "SOURCES;DEPS" ${ARGN})
  if(A_TEST_ONLY AND NOT EDGEFLIGHT_BUILD_TESTS)
    return()
  endif()
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_DEPS})
  target_compile_options(${name} PRIVATE ${EF_WARNINGS})
  if(NOT A_TEST_ONLY)
    install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endfunction()

# ef_test(NAME SOURCES ... [DEPS ...] [LABELS unit|integration ...] [TIMEOUT s] [ENV VAR=value ...]
#         [RUNS target ...] [DEFINITIONS DEF ...] [DATASET])
# GoogleTest binary (build/tests/bin/NAME) registered with ctest; Fast DDS never reads a stray
# DEFAULT_FASTRTPS_PROFILES.xml from the working directory in tests. RUNS: executables the test
# starts (built first). DATASET: the tests with RealData in their name need the recorded dataset
# (tests/support require_dataset.hpp); they run as their own ctest entry NAME_realdata, reported
# as skipped when the dataset is absent. Nothing is built with EDGEFLIGHT_BUILD_TESTS=OFF.
function(ef_test name)
  if(NOT EDGEFLIGHT_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(A "DATASET" "TIMEOUT" "SOURCES;DEPS;LABELS;ENV;RUNS;DEFINITIONS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  # ctest runs it by target; build/bin keeps the tools and the processes tests start (EF_BIN_DIR).
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)
  target_link_libraries(${name} PRIVATE ${A_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_options(${name} PRIVATE ${EF_WARNINGS})
  if(A_DEFINITIONS)
    target_compile_definitions(${name} PRIVATE ${A_DEFINITIONS})
  endif()
  if(A_RUNS)
    add_dependencies(${name} ${A_RUNS})
  endif()
  if(NOT A_LABELS)
    set(A_LABELS unit)
  endif()
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 300)
  endif()
  set(tests ${name})
  if(A_DATASET)
    target_link_libraries(${name} PRIVATE ef_testsupport)
    add_test(NAME ${name} COMMAND ${name} --gtest_filter=-*RealData*)
    add_test(NAME ${name}_realdata COMMAND ${name} --gtest_filter=*RealData*)
    list(APPEND tests ${name}_realdata)
    # The message of testsupport::dataset_missing (kDatasetMissing); "Running 0 tests": DATASET
    # was given but no test carries RealData in its name.
    set_tests_properties(${name}_realdata PROPERTIES
      SKIP_REGULAR_EXPRESSION "recorded dataset not found"
      FAIL_REGULAR_EXPRESSION "Running 0 tests")
  else()
    add_test(NAME ${name} COMMAND ${name})
  endif()
  set_tests_properties(${tests} PROPERTIES
    LABELS "${A_LABELS}" TIMEOUT ${A_TIMEOUT}
    ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1;EF_SOURCE_DIR=${CMAKE_SOURCE_DIR};EF_BIN_DIR=${CMAKE_BINARY_DIR}/bin;${A_ENV}")
  if("integration" IN_LIST A_LABELS)
    # Multi-process tests run real-time pipelines (25 Hz frames, 500 Hz IMU, 1 kHz recording):
    # two of them at once on a 2-core machine starve each other, so they take turns while the
    # unit tests run beside them.
    set_tests_properties(${tests} PROPERTIES RESOURCE_LOCK realtime_processes)
  endif()
endfunction()

# ef_benchmark(NAME SOURCES ... [DEPS ...])  Google Benchmark binary, not a test; not built with
# EDGEFLIGHT_BUILD_TESTS=OFF.
function(ef_benchmark name)
  if(NOT EDGEFLIGHT_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_DEPS} benchmark::benchmark)
  target_compile_options(${name} PRIVATE ${EF_WARNINGS})
endfunction()

# ef_idl_library(TARGET Name...): runs fastddsgen on idl/Name.idl into the build tree and
# builds one library of the generated types. The IDL text itself is embedded as a string
# (ef_idl_texts.hpp) so that tools can publish self-describing schemas (MCAP omgidl).
function(ef_idl_library target)
  find_program(FASTDDSGEN fastddsgen REQUIRED)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/gen)
  set(srcs)
  set(idls)
  foreach(n ${ARGN})
    set(idl ${CMAKE_CURRENT_SOURCE_DIR}/${n}.idl)
    set(gen ${out}/${n}.cxx ${out}/${n}.h ${out}/${n}PubSubTypes.cxx ${out}/${n}PubSubTypes.h)
    add_custom_command(OUTPUT ${gen}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
      COMMAND ${FASTDDSGEN} -replace -d ${out} ${idl} > /dev/null
      DEPENDS ${idl}
      COMMENT "fastddsgen ${n}.idl")
    list(APPEND srcs ${out}/${n}.cxx ${out}/${n}PubSubTypes.cxx)
    list(APPEND idls ${idl})
  endforeach()
  set(texts ${out}/ef_idl_texts.hpp)
  string(REPLACE ";" "|" idl_arg "${idls}")
  add_custom_command(OUTPUT ${texts}
    COMMAND ${CMAKE_COMMAND} -DOUT=${texts} -DIDLS=${idl_arg} -P ${CMAKE_SOURCE_DIR}/cmake/EmbedIdl.cmake
    DEPENDS ${idls} ${CMAKE_SOURCE_DIR}/cmake/EmbedIdl.cmake
    VERBATIM
    COMMENT "embedding IDL texts")
  add_library(${target} STATIC ${srcs} ${texts})
  # Installed, the same headers live in include/edgeflight/msgs (cmake/EdgeFlightPackage.cmake):
  # both <edgeflight/msgs/ImuSample.h> and "ImuSample.h", as in this tree, find them.
  target_include_directories(${target} SYSTEM PUBLIC $<BUILD_INTERFACE:${out}>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/edgeflight/msgs>)
  target_link_libraries(${target} PUBLIC fastcdr fastrtps)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON
                        EF_GENERATED_DIR ${out} EF_IDL_FILES "${idls}")
endfunction()
