# edgeflow_service's DDS adapter (frames + IMU in, EdgeFlowResult with the rotation over each
# axis's horizon out). Gyro integration and the camera model come from ef_geometry, shared with
# the controller, so both agree on what the rotation means in pixels.
ef_library(ef_edgeflow_node
  SOURCES src/edgeflow_node.cpp
  PUBLIC_DEPS ef_edgeflow_core ef_geometry ef_runtime Eigen3::Eigen)

ef_test(ef_edgeflow_node_test SOURCES test/config_test.cpp DEPS ef_edgeflow_node LABELS unit)
