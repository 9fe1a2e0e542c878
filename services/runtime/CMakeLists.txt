# The shared runtime every EdgeFlight process links.
ef_library(ef_runtime
  SOURCES src/scheduling.cpp src/app.cpp src/executor.cpp src/logging.cpp src/node.cpp src/qos.cpp
          src/raw_type.cpp src/security.cpp src/topics.cpp src/topic_catalog.cpp src/node_info.cpp
  PUBLIC_DEPS ef_version ef_config_yaml ef_msgs fastrtps fastcdr spdlog::spdlog yaml-cpp CLI11::CLI11 Threads::Threads)

ef_test(runtime_unit_test
  SOURCES test/scheduling_test.cpp test/qos_test.cpp test/topics_test.cpp test/executor_test.cpp
          test/logging_test.cpp test/security_files_test.cpp test/topic_catalog_test.cpp
  DEPS ef_runtime)
