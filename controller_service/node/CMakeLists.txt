# controller_service DDS adapter: EdgeFlowResult / ImuSample / references / commands in,
# VelocityEstimate / AttitudeSetpoint / ControllerStatus out.
ef_library(ef_controller_node
  SOURCES src/controller_node.cpp
  PUBLIC_DEPS ef_controller_core ef_runtime)

ef_test(ef_controller_node_test SOURCES test/config_test.cpp
  DEPS ef_controller_node LABELS unit)
