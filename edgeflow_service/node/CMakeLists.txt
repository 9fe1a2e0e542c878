# edgeflow_service's DDS adapter (frames + IMU in, EdgeFlowResult out).
ef_library(ef_edgeflow_node
  SOURCES src/edgeflow_node.cpp src/gyro_shift.cpp
  PUBLIC_DEPS ef_edgeflow_core ef_runtime Eigen3::Eigen
  DEPS ef_offline)

ef_test(edgeflow_node_test SOURCES test/gyro_shift_test.cpp DEPS ef_edgeflow_node)
