#include "edgeflight/runtime/topics.hpp"

#include <gtest/gtest.h>

namespace edgeflight::runtime {
namespace {

TEST(Topics, VehiclePrefix) {
  EXPECT_EQ(vehicle_topic("pocket1", topic::kStereoFrame), "pocket1/hw/stereo_frame");
  EXPECT_EQ(vehicle_topic("drone_B", topic::kFlow), "drone_B/edgeflow/flow");
}

TEST(Topics, BadVehicleNames) {
  for (const char* bad : {"", "1abc", "a/b", "a b", "a-b"}) {
    EXPECT_THROW(vehicle_topic(bad, topic::kImu), std::invalid_argument) << bad;
  }
  EXPECT_THROW(validate_vehicle_name(std::string(64, 'a')), std::invalid_argument);
  EXPECT_NO_THROW(validate_vehicle_name(std::string(63, 'a')));
}

TEST(Topics, BadSuffix) {
  EXPECT_THROW(vehicle_topic("pocket1", ""), std::invalid_argument);
  EXPECT_THROW(vehicle_topic("pocket1", "/hw/imu"), std::invalid_argument);
}

TEST(Topics, Split) {
  std::string v, s;
  ASSERT_TRUE(split_vehicle_topic("pocket1/hw/imu", v, s));
  EXPECT_EQ(v, "pocket1");
  EXPECT_EQ(s, "hw/imu");
  EXPECT_FALSE(split_vehicle_topic("noslash", v, s));
}

}  // namespace
}  // namespace edgeflight::runtime
