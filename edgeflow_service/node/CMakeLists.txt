# edgeflow_service's DDS adapter (frames + IMU in, EdgeFlowResult out). Gyro integration and the
# camera model are the controller's, so both services agree on rotation.
ef_library(ef_edgeflow_node
  SOURCES src/edgeflow_node.cpp
  PUBLIC_DEPS ef_edgeflow_core ef_controller_core ef_runtime Eigen3::Eigen
  DEPS ef_offline ef_controller_node)
