#include "edgeflight/runtime/ros2_names.hpp"

#include <gtest/gtest.h>

#include "edgeflight/runtime/raw_type.hpp"

namespace edgeflight::runtime {
namespace {

TEST(Ros2Names, TopicsBothWays) {
  EXPECT_EQ(wire_topic_name("pocket1/hw/imu", true), "rt/pocket1/hw/imu");
  EXPECT_EQ(wire_topic_name("edgeflight/heartbeat", true), "rt/edgeflight/heartbeat");
  EXPECT_EQ(wire_topic_name("pocket1/hw/imu", false), "pocket1/hw/imu");
  EXPECT_EQ(topic_from_wire("rt/pocket1/hw/imu", true), "pocket1/hw/imu");
  EXPECT_EQ(topic_from_wire("pocket1/hw/imu", false), "pocket1/hw/imu");
  // Names a ROS 2-mode node never produces: it cannot match them.
  EXPECT_EQ(topic_from_wire("pocket1/hw/imu", true), std::nullopt);
  EXPECT_EQ(topic_from_wire("rt/", true), std::nullopt);
  EXPECT_EQ(topic_from_wire("rq/pocket1/srvRequest", true), std::nullopt);
}

TEST(Ros2Names, TypesBothWays) {
  EXPECT_EQ(wire_type_name("edgeflight::msg::ImuSample", true), "edgeflight_msgs::msg::dds_::ImuSample_");
  EXPECT_EQ(wire_type_name("edgeflight::msg::ImuSample", false), "edgeflight::msg::ImuSample");
  EXPECT_EQ(type_from_wire("edgeflight_msgs::msg::dds_::ImuSample_", true), "edgeflight::msg::ImuSample");
  EXPECT_EQ(type_from_wire("edgeflight_msgs::msg::dds_::ImuSample_", false),
            "edgeflight_msgs::msg::dds_::ImuSample_");
  // Not EdgeFlight types: left alone both ways.
  EXPECT_EQ(wire_type_name("sensor_msgs::msg::Imu", true), "sensor_msgs::msg::Imu");
  EXPECT_EQ(type_from_wire("sensor_msgs::msg::dds_::Imu_", true), "sensor_msgs::msg::dds_::Imu_");
  EXPECT_EQ(type_from_wire("edgeflight_msgs::msg::dds_::ImuSample", true), "edgeflight_msgs::msg::dds_::ImuSample");
}

TEST(Ros2Names, EveryKnownTypeRoundTrips) {
  for (const auto& t : known_types()) {
    const std::string wire = wire_type_name(t.type_name, true);
    EXPECT_EQ(wire, "edgeflight_msgs::msg::dds_::" + t.idl_name + "_");
    EXPECT_EQ(type_from_wire(wire, true), t.type_name);
  }
}

TEST(Ros2Names, EnvValue) {
  EXPECT_FALSE(ros2_from_env_value(nullptr));
  for (const char* off : {"", "0", "false", "No", "OFF"}) EXPECT_FALSE(ros2_from_env_value(off)) << off;
  for (const char* on : {"1", "true", "YES", "on"}) EXPECT_TRUE(ros2_from_env_value(on)) << on;
  EXPECT_THROW(ros2_from_env_value("2"), std::invalid_argument);
  EXPECT_THROW(ros2_from_env_value("ros2"), std::invalid_argument);
}

}  // namespace
}  // namespace edgeflight::runtime
