# ef_offline: `efctl flow` and `efctl eval` (EdgeFlow over recorded sequences, evaluation vs OptiTrack).
set(EF_OFFLINE_SOURCES
  src/cli_util.cpp src/config_file.cpp src/flow_run.cpp src/histograms.cpp src/metrics.cpp
  src/eval.cpp src/simulate.cpp src/flow_cmd.cpp src/eval_cmd.cpp src/paper_method.cpp src/protocol.cpp src/ablation.cpp
  src/sensor_stats.cpp src/sensor_stats_cmd.cpp src/filtered.cpp src/axis_fit.cpp src/calibrate_cmd.cpp
  src/latency_fit.cpp
  src/eval_stack.cpp)
ef_library(ef_offline
  SOURCES ${EF_OFFLINE_SOURCES}
  PUBLIC_DEPS ef_edgeflow_core ef_controller_core ef_geometry ef_dataset ef_sim CLI11::CLI11
  DEPS ef_edgeflow_board ef_config_yaml ef_plot ef_introspection ef_mcap yaml-cpp)
if(TARGET ef_baselines)
  # Only the Lucas-Kanade baseline of `efctl eval` needs OpenCV (ef_baselines); without it eval
  # compares EdgeFlow alone and says so.
  target_link_libraries(ef_offline PRIVATE ef_baselines)
endif()

ef_executable(ef_offline_cli SOURCES tools/ef_offline_cli.cpp DEPS ef_offline TEST_ONLY)

ef_test(ef_offline_unit_test SOURCES test/offline_unit_test.cpp DEPS ef_offline LABELS unit)
ef_test(ef_offline_cli_test SOURCES test/offline_cli_test.cpp DEPS ef_dataset LABELS integration TIMEOUT 600
  RUNS ef_offline_cli DATASET)
ef_test(ef_offline_sensor_stats_test SOURCES test/sensor_stats_test.cpp DEPS ef_offline LABELS unit)
ef_test(ef_offline_filtered_test SOURCES test/filtered_test.cpp DEPS ef_offline LABELS unit)
ef_test(ef_offline_board_test SOURCES test/board_cli_test.cpp DEPS ef_dataset ef_edgeflow_board LABELS integration
  TIMEOUT 300 RUNS ef_offline_cli)
