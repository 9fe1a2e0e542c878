# Multi-process tests over real Fast DDS.
ef_executable(ef_testnode SOURCES testnode.cpp DEPS ef_runtime)

ef_test(dds_integration_test
  SOURCES dds_integration_test.cpp
  DEPS ef_testsupport
  LABELS integration TIMEOUT 600)
add_dependencies(dds_integration_test ef_testnode efctl)
