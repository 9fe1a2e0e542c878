# efctl, the multi-tool: live inspection here; offline and recording commands come from their libraries.
ef_executable(efctl
  SOURCES src/main.cpp src/discovery.cpp src/tool_node.cpp src/inspection.cpp
  DEPS ef_runtime ef_introspection)
if(TARGET ef_offline)
  target_link_libraries(efctl PRIVATE ef_offline)
  target_compile_definitions(efctl PRIVATE EF_HAVE_OFFLINE)
endif()
