# Controller algorithm core: no DDS, no logging, no clocks, no per-step allocation.
ef_library(ef_controller_core
  SOURCES
    src/types.cpp
    src/velocity_estimator.cpp
    src/guidance.cpp
    src/mode_machine.cpp
    src/controller.cpp
  PUBLIC_DEPS ef_geometry ef_commands Eigen3::Eigen)

ef_test(ef_controller_core_test
  SOURCES test/velocity_estimator_test.cpp
          test/guidance_test.cpp test/controller_test.cpp
  DEPS ef_controller_core ef_testsupport LABELS unit)

# Simulator frames -> EdgeFlow core -> controller -> simulator set-points (cross-component).
ef_test(ef_controller_closed_loop_test SOURCES test/closed_loop_sim_test.cpp
  DEPS ef_controller_core ef_edgeflow_core ef_sim LABELS integration)
