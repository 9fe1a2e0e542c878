# The ROS 2 package edgeflight_msgs, generated from the IDL into the build tree at build time.
ef_library(ef_ros2_msgs
  SOURCES src/msg_package.cpp
  PUBLIC_DEPS ef_introspection
  DEPS ef_runtime)

# A build step, not a user tool: not installed, and kept out of build/bin.
add_executable(ef_ros2_msgs_gen src/main.cpp)
target_link_libraries(ef_ros2_msgs_gen PRIVATE ef_ros2_msgs ef_introspection ef_version)
target_compile_options(ef_ros2_msgs_gen PRIVATE ${EF_WARNINGS})
set_target_properties(ef_ros2_msgs_gen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tools)

set(EF_ROS2_PACKAGE_DIR ${CMAKE_BINARY_DIR}/ros2/edgeflight_msgs)
add_custom_command(OUTPUT ${EF_ROS2_PACKAGE_DIR}/package.xml
  COMMAND ef_ros2_msgs_gen ${EF_ROS2_PACKAGE_DIR}
  DEPENDS ef_ros2_msgs_gen
  COMMENT "ROS 2 package edgeflight_msgs from the IDL")
add_custom_target(ef_ros2_package ALL DEPENDS ${EF_ROS2_PACKAGE_DIR}/package.xml)
install(DIRECTORY ${EF_ROS2_PACKAGE_DIR}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/edgeflight/ros2/edgeflight_msgs)

ef_test(ros2_msgs_test
  SOURCES test/msg_package_test.cpp
  DEPS ef_ros2_msgs ef_introspection ef_msgs
  LABELS unit)
