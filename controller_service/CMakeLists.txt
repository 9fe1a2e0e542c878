# Controller: de-rotation, velocity estimation, guidance and flight modes.
add_subdirectory(core)
add_subdirectory(node)

ef_executable(controller_service SOURCES main.cpp DEPS ef_controller_node)

# Scripted inputs for the multi-process test (tests/integration/controller_integration_test.cpp).
ef_executable(controller_test_inputs SOURCES test/fake_inputs.cpp DEPS ef_runtime TEST_ONLY)
