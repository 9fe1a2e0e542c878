# recording_fuzz: damaged recordings and dataset folders through every reader (see its source).
ef_executable(recording_fuzz SOURCES recording_fuzz.cpp DEPS ef_mcap ef_introspection ef_msgs TEST_ONLY)

if(NOT EDGEFLIGHT_SANITIZE)
  # The run uses efctl and the driver built with ASan + UBSan in build/sanitized (only those two
  # targets and what they link). `./edgeflight test` builds it before ctest.
  set(EF_SANITIZED_DIR ${CMAKE_BINARY_DIR}/sanitized)
  set(launcher)
  if(CMAKE_CXX_COMPILER_LAUNCHER)
    set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} -DCMAKE_C_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
  endif()
  add_custom_target(sanitized_tools
    COMMAND ${CMAKE_COMMAND} -S ${CMAKE_SOURCE_DIR} -B ${EF_SANITIZED_DIR} -G ${CMAKE_GENERATOR}
            -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEDGEFLIGHT_SANITIZE=ON ${launcher}
    COMMAND ${CMAKE_COMMAND} --build ${EF_SANITIZED_DIR} --target efctl recording_fuzz
    USES_TERMINAL
    COMMENT "efctl and recording_fuzz with AddressSanitizer + UndefinedBehaviorSanitizer")
  # A bounded run (count and time); for a longer one: build/sanitized/bin/recording_fuzz --efctl
  # build/sanitized/bin/efctl --cases 100000 --seconds 3600 [--recording FLIGHT.mcap] (RECORDING.md).
  add_test(NAME recording_fuzz_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${EF_SANITIZED_DIR}/bin
            --cases 3000 --seconds 900 --work ${CMAKE_BINARY_DIR}/fuzz_work)
  # It keeps a core busy for ~10 min under ASan: beside a real-time multi-process test on a 2-core
  # machine it starves it (the secured stack's authentication handshakes then miss their 30 s),
  # so it takes turns with them like they do with each other (ef_test's realtime_processes).
  set_tests_properties(recording_fuzz_test PROPERTIES LABELS fuzz TIMEOUT 1200 RESOURCE_LOCK realtime_processes
    ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1;ASAN_OPTIONS=detect_leaks=0:new_delete_type_mismatch=0;UBSAN_OPTIONS=print_stacktrace=1")
# new_delete_type_mismatch=0: libfastrtps 2.9 itself deletes an RTPSWriter through a base of another
# size when a participant is torn down (~RTPSWriter, seen on every efctl play); that is the library's,
# not ours, and would hide every other finding. Leaks: Fast DDS keeps singletons to process exit.
endif()
