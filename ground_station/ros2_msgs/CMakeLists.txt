# The ROS 2 package edgeflight_msgs, generated from the IDL into the build tree at build time.
ef_library(ef_ros2_msgs
  SOURCES src/msg_package.cpp
  PUBLIC_DEPS ef_introspection
  DEPS ef_runtime)

ef_executable(ef_ros2_msgs_gen
  SOURCES src/main.cpp
  DEPS ef_ros2_msgs ef_introspection ef_version)

set(EF_ROS2_PACKAGE_DIR ${CMAKE_BINARY_DIR}/ros2/edgeflight_msgs)
set(EF_ROS2_PACKAGE_DIR ${EF_ROS2_PACKAGE_DIR} PARENT_SCOPE)
add_custom_command(OUTPUT ${EF_ROS2_PACKAGE_DIR}/package.xml
  COMMAND ef_ros2_msgs_gen ${EF_ROS2_PACKAGE_DIR}
  DEPENDS ef_ros2_msgs_gen
  COMMENT "ROS 2 package edgeflight_msgs from the IDL")
add_custom_target(ef_ros2_package ALL DEPENDS ${EF_ROS2_PACKAGE_DIR}/package.xml)
install(DIRECTORY ${EF_ROS2_PACKAGE_DIR}/ DESTINATION share/edgeflight/ros2/edgeflight_msgs)

ef_test(ros2_msgs_test
  SOURCES test/msg_package_test.cpp
  DEPS ef_ros2_msgs ef_introspection ef_msgs
  LABELS unit)
