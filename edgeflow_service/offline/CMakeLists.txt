# ef_offline: `efctl flow` and `efctl eval` (EdgeFlow over recorded sequences, evaluation vs OptiTrack).
set(EF_OFFLINE_SOURCES
  src/cli_util.cpp src/config_file.cpp src/flow_run.cpp src/histograms.cpp src/metrics.cpp
  src/flow_cmd.cpp src/eval_cmd.cpp)
ef_library(ef_offline
  SOURCES ${EF_OFFLINE_SOURCES}
  PUBLIC_DEPS ef_edgeflow_core ef_dataset CLI11::CLI11
  DEPS ef_plot ef_runtime yaml-cpp)

ef_executable(ef_offline_cli SOURCES tools/ef_offline_cli.cpp DEPS ef_offline)
