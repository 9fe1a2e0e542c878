add_subdirectory(core)
add_subdirectory(node)
ef_executable(edgeflow_service SOURCES main.cpp DEPS ef_edgeflow_node ef_edgeflow_board)
