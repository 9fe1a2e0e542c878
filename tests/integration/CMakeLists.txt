# Multi-process tests over real Fast DDS.
ef_executable(ef_testnode SOURCES testnode.cpp DEPS ef_runtime)

ef_test(dds_integration_test
  SOURCES dds_integration_test.cpp
  DEPS ef_testsupport
  LABELS integration TIMEOUT 600)
add_dependencies(dds_integration_test ef_testnode efctl)

ef_test(edgeflow_service_test
  SOURCES edgeflow_service_test.cpp
  DEPS ef_testsupport ef_runtime
  LABELS integration TIMEOUT 300)
add_dependencies(edgeflow_service_test ef_testnode edgeflow_service)

# ground_station under tmux and in --script --headless mode against a fake vehicle (domains 60-69).
ef_test(console_test
  SOURCES console_test.cpp
  DEPS ef_testsupport
  LABELS integration TIMEOUT 300)
add_dependencies(console_test ground_station console_fake_vehicle)

# controller_service against scripted inputs from controller_test_inputs (domains 50-59).
ef_test(controller_integration_test
  SOURCES controller_integration_test.cpp
  DEPS ef_testsupport ef_runtime
  LABELS integration TIMEOUT 300)
add_dependencies(controller_integration_test controller_service controller_test_inputs)
