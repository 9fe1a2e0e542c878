#pragma once
// The one mapping between EdgeFlight's names and ROS 2's, for the ROS 2 wire mode (--ros2,
// EF_ROS2=1). ROS 2 (rmw_fastrtps, rmw_cyclonedds) puts topic "/a/b" on the wire as DDS topic
// "rt/a/b" and message edgeflight_msgs/msg/T as DDS type "edgeflight_msgs::msg::dds_::T_"; the
// samples themselves are plain CDR in both worlds, so only the names change.
//
// Everything above the node speaks EdgeFlight names ("pocket1/hw/imu", "edgeflight::msg::ImuSample");
// only what goes on the wire, and what discovery reports from it, uses the mapped names.
#include <optional>
#include <string>
#include <string_view>

namespace edgeflight::runtime {

inline constexpr std::string_view kRos2Package = "edgeflight_msgs";  // the generated ROS 2 message package
inline constexpr std::string_view kRos2TopicPrefix = "rt/";

// "pocket1/hw/imu" -> "rt/pocket1/hw/imu" in ROS 2 mode, unchanged otherwise.
std::string wire_topic_name(std::string_view topic, bool ros2);
// The inverse; nullopt when `wire` is not a name this mode produces (in ROS 2 mode: no "rt/"
// prefix, or nothing after it), i.e. a topic a node in this mode can never match.
std::optional<std::string> topic_from_wire(std::string_view wire, bool ros2);

// "edgeflight::msg::ImuSample" -> "edgeflight_msgs::msg::dds_::ImuSample_" in ROS 2 mode; names
// outside the edgeflight::msg module (not EdgeFlight types) and every name in normal mode unchanged.
std::string wire_type_name(std::string_view type_name, bool ros2);
// The inverse: "edgeflight_msgs::msg::dds_::ImuSample_" -> "edgeflight::msg::ImuSample" in ROS 2
// mode; anything else unchanged.
std::string type_from_wire(std::string_view wire, bool ros2);

// The environment variable that switches a whole launch to ROS 2 mode ("1", "true", "yes", "on"
// switch it on; "0", "false", "no", "off" or empty leave it off). Throws std::invalid_argument
// for any other value, so that a typo does not silently run the other mode.
inline constexpr const char* kRos2EnvVar = "EF_ROS2";
bool ros2_from_env_value(const char* value);

}  // namespace edgeflight::runtime
