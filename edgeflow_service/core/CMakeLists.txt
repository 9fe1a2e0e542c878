# EdgeFlow algorithm core: no DDS, no logging, no clocks, no per-frame allocation.
ef_library(ef_edgeflow_core
  SOURCES
    src/edgeflow.cpp
    src/config.cpp
    src/compensation.cpp
    src/kernels.cpp
    src/histogram.cpp
    src/matching.cpp
    src/line_fit.cpp
    src/stereo.cpp
    src/height_filter.cpp
    src/horizon.cpp
    src/quality.cpp
    src/refine.cpp
  PUBLIC_DEPS ef_config)

# Synthetic renderer shared by the tests and tests/bench (photo + exact known motion).
ef_library(ef_edgeflow_test_support
  SOURCES test/support/synthetic.cpp
  INCLUDE test/support/include
  PUBLIC_DEPS ef_edgeflow_core ef_dataset
  TEST_ONLY)

ef_test(ef_edgeflow_synthetic_test SOURCES test/synthetic_test.cpp
  DEPS ef_edgeflow_core ef_edgeflow_test_support LABELS unit)

ef_test(ef_edgeflow_core_test
  SOURCES test/histogram_test.cpp test/matching_test.cpp test/line_fit_test.cpp test/stereo_test.cpp
          test/edgeflow_test.cpp test/compensation_test.cpp test/height_filter_test.cpp
  DEPS ef_edgeflow_core ef_edgeflow_test_support LABELS unit)

# Own binary: it replaces the global operator new/delete to count allocations.
ef_test(ef_edgeflow_allocation_test SOURCES test/allocation_test.cpp
  DEPS ef_edgeflow_core ef_edgeflow_test_support LABELS unit)

# The board calibration file (board_file.hpp): YAML, so not in the core itself; shared by
# edgeflow_service and the ground tools that read or write it.
ef_library(ef_edgeflow_board SOURCES src/board_file.cpp PUBLIC_DEPS ef_edgeflow_core DEPS ef_config_yaml)
